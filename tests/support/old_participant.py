"""The simulated participant before trial-to-trial variation: oracle of tests/test_variation.py.

Copied from study/trial/participants.py as it was at main 55556d0 (no per-trial
draws, no practice or fatigue); with every spread and rate at 0 the participant
of today must give the same commands, bit for bit. Only the participant class is
used (its ``end_trial`` takes the trial loop's new ``task`` and ignores it);
its config is today's :class:`~study.trial.participants.SimulatedConfig`.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from study.trial.participants import SimulatedConfig
from study.trial.tasks import Task
from study.trial.teleop import (
    IDLE,
    InterfaceConfig,
    JoystickCommand,
    Observation,
    Participant,
)

CONTROL_DT = 0.02  # [s]; the participant counts time in control steps


def _length(v: np.ndarray) -> float:
    """``float(np.linalg.norm(v))`` of a vector, computed the same way (``sqrt(v . v)``), faster."""
    return math.sqrt(float(v.dot(v)))


class OldSimulatedParticipant(Participant):
    """A simulated person at the joystick.

    Args:
        config: The participant's parameters.
        interface: The teleoperation interface (its top speed converts wanted
            velocities into deflections).
    """

    def __init__(
        self, config: SimulatedConfig | None = None, interface: InterfaceConfig | None = None
    ) -> None:
        self.config = config or SimulatedConfig()
        self.interface = interface or InterfaceConfig()
        self.trust = 0.0
        self._rng = np.random.default_rng(0)
        self._task: Task | None = None

    # ------------------------------------------------------------------ trial life cycle
    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Start a trial of ``task``; the noise stream comes from ``rng``."""
        cfg = self.config
        self._task = task
        self._rng = rng
        self._style = cfg.style_for(task.name)
        self._history: deque[Observation] = deque(maxlen=round(cfg.delay / CONTROL_DT) + 1)
        self._via: np.ndarray | None = None
        self._phase = 0
        self._pushing = True
        self._mode_time = 0.0
        self._disagree = 0.0
        self._probe_helped = False
        self._probe_after = self._effective(cfg.probe_after, 0.5)
        self._own_time: float | None = None  # set from the first observation

    def own_time(self, obs: Observation) -> float:
        """How long this participant would take alone from ``obs`` (the trial's start) [s]."""
        cfg = self.config
        task = self._task
        length = _length(obs.target - obs.ee)
        if self._style == "arc":
            length += 2.0 * cfg.arc_rise
        if task is not None and task.kind == "skill":
            length += task.amount
        cruise = cfg.speed * self.interface.max_speed
        if self._style == "cautious":
            cruise *= cfg.cautious_speed / 1.2  # and its slow final descent
        return cfg.delay + length / cruise + 1.0

    def end_trial(self, success: bool, assisted: bool, task: str | None = None) -> None:
        """Build trust after an assisted success (co-adaptation)."""
        if success and assisted and self.config.trust_rate > 0:
            self.trust += self.config.trust_rate * (self.config.trust_max - self.trust)

    @property
    def pushing(self) -> bool:
        """Whether the hand is on the joystick (False while it watches the robot)."""
        return bool(getattr(self, "_pushing", True))

    def _effective(self, value: float, shrink: float) -> float:
        return value * (1.0 - shrink * self.trust)

    # ------------------------------------------------------------------ the wanted motion
    def wanted_velocity(self, obs: Observation) -> np.ndarray:
        """End-effector velocity [m/s] this participant wants, seeing ``obs``."""
        cfg = self.config
        cruise = cfg.speed * self.interface.max_speed
        if self._style == "cautious":
            cruise *= cfg.cautious_speed
        goal = obs.target
        if not obs.grasped and self._style != "direct":
            goal = self._styled_goal(obs)
            if self._style == "cautious" and self._phase == 1:
                cruise *= cfg.cautious_speed  # the final descent is slower still
        err = goal - obs.ee
        dist = _length(err)
        if dist < 1e-9:
            return np.zeros(3)
        return err * (min(cruise, cfg.gain * dist) / dist)

    def _styled_goal(self, obs: Observation) -> np.ndarray:
        cfg = self.config
        if self._via is None:
            start, target = obs.ee, obs.target
            if self._style == "arc":
                mid = 0.5 * (start + target)
                mid[2] = max(start[2], target[2]) + cfg.arc_rise
                self._via = mid
            else:  # cautious: above the target first
                self._via = target + np.array([0.0, 0.0, cfg.cautious_height])
        if self._phase == 0:
            to_via = _length(self._via - obs.ee)
            horizontal_left = _length((obs.target - obs.ee)[:2])
            via_left = _length((obs.target - self._via)[:2])
            if to_via < 0.03 or (self._style == "arc" and horizontal_left < via_left):
                self._phase = 1
        return self._via if self._phase == 0 else obs.target

    # ------------------------------------------------------------------ intervention
    def _agrees(self, obs: Observation, wanted: np.ndarray) -> bool:
        cfg = self.config
        want = _length(wanted)
        if want < 0.005:  # nothing left to do
            return True
        if cfg.impatience > 0 and self._own_time is not None:
            due = min(1.0, obs.t / (cfg.impatience * self._own_time))
            if obs.progress < due:  # behind schedule: slow help is not enough
                return False
        moved = obs.ee_velocity
        speed = _length(moved)
        floor = 0.3
        cos_needed = cfg.agree_cos - self.trust * (cfg.agree_cos - floor)
        if speed < self._effective(cfg.agree_speed, 1.0) * want or speed < 1e-9:
            return False
        return float(moved @ wanted) / (speed * want) >= cos_needed

    def command(self, obs: Observation) -> JoystickCommand:
        """Decide this step's command from what was seen ``delay`` ago."""
        cfg = self.config
        if self._own_time is None:
            self._own_time = self.own_time(obs)
        self._history.append(obs)
        seen = self._history[0]
        if obs.t < cfg.delay:  # still reacting to the start of the trial
            return IDLE
        wanted = self.wanted_velocity(seen)
        self._mode_time += CONTROL_DT
        if self._pushing:
            if self._mode_time >= self._probe_after:
                self._pushing, self._mode_time, self._disagree = False, 0.0, 0.0
                self._probe_helped = False
        elif self._mode_time > cfg.delay:  # what it sees now happened after letting go
            if self._agrees(seen, wanted):
                self._disagree = 0.0
                if not self._probe_helped:
                    self._probe_helped = True
                    self._probe_after = self._effective(cfg.probe_after, 0.5)
            else:
                self._disagree += CONTROL_DT
                if self._disagree >= cfg.patience:
                    if not self._probe_helped:
                        self._probe_after = min(
                            self._probe_after * cfg.probe_backoff, cfg.probe_max
                        )
                    self._pushing, self._mode_time = True, 0.0
        if not self._pushing:
            return IDLE
        return self._deflect(wanted)

    def _deflect(self, wanted: np.ndarray) -> JoystickCommand:
        cfg = self.config
        u = wanted / self.interface.max_speed
        if cfg.sigma > 0:
            u = u + self._rng.normal(0.0, cfg.sigma, 3)
        if _length(u) < cfg.deadband:
            return IDLE
        return JoystickCommand(u)  # which clips each axis to [-1, 1]
