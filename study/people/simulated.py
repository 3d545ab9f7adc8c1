"""The simulated participant: a person at the joystick with a personal style.

A simulated participant steers the end effector along its personal path for
the task (:data:`~study.people.table.STYLES`), adds Gaussian noise to the joystick deflection, and
sees the world with a reaction delay. It does not push all the time: after
pushing for a while it lets go to see what the robot does on its own, keeps
its hand off while the robot moves the way it wants (direction and speed), and
pushes again when the robot does not. A probe that finds no help makes it wait
longer before the next one. With co-adaptation on, assisted successes build
trust, which widens what counts as "the way I want" and shortens the wait.
Before each trial it draws that trial's speed, reaction delay, path shape and
start hesitation, and practice and fatigue stretch its time
(:mod:`study.people.variation`; all off by default). Its parameters are
:class:`~study.people.config.SimulatedConfig` (defaults, units and bounds in
:data:`study.people.table.PARAMETERS`).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from study.people.config import SimulatedConfig
from study.people.variation import TrialDraw, draw_trial
from study.trial.tasks import Task
from study.trial.teleop import IDLE, InterfaceConfig, JoystickCommand, Observation, Participant

CONTROL_DT = 0.02  # [s]; the participant counts time in control steps


def _length(v: np.ndarray) -> float:
    """``float(np.linalg.norm(v))`` of a vector, computed the same way (``sqrt(v . v)``), faster."""
    return math.sqrt(float(v.dot(v)))


def _sideways(v: np.ndarray) -> np.ndarray:
    """The horizontal unit vector 90 degrees left of ``v``'s horizontal part (0 if vertical)."""
    norm = math.hypot(float(v[0]), float(v[1]))
    if norm < 1e-9:
        return np.zeros(3)
    return np.array([-float(v[1]) / norm, float(v[0]) / norm, 0.0])


class SimulatedParticipant(Participant):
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
        self.trials_of: dict[str, int] = {}  # trials done per task (practice)
        self.trials_done = 0  # trials done in the session (fatigue)
        self.draw: TrialDraw = draw_trial(self.config, self.config.style, self._rng, 1, 1)

    # ------------------------------------------------------------------ trial life cycle
    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Start a trial of ``task``: draw its values; the noise stream comes from ``rng``."""
        cfg = self.config
        self._task = task
        self._rng = rng
        self._style = cfg.style_for(task.name)
        self.draw = draw_trial(
            cfg, self._style, rng, self.trials_of.get(task.name, 0) + 1, self.trials_done + 1
        )
        self._start = self.draw.delay + self.draw.hesitation
        # The delay seen in whole control steps: rounded as it always was for a fixed delay;
        # a drawn one rounded down, so that after letting go the first observation judged
        # is one after the hand was off, as with the default 0.2 s (rounding up would let the
        # participant take its own last push for the robot's help in about half the trials).
        lag = self.draw.delay / CONTROL_DT
        steps = math.floor(lag) if cfg.delay_cv > 0 else round(lag)
        self._history: deque[Observation] = deque(maxlen=steps + 1)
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
        cfg, draw = self.config, self.draw
        task = self._task
        length = _length(obs.target - obs.ee)
        if self._style == "arc":
            length += 2.0 * draw.via_height
        if task is not None and task.kind == "skill":
            length += task.amount
        cruise = draw.speed * self.interface.max_speed
        if self._style == "cautious":
            cruise *= cfg.cautious_speed / 1.2  # and its slow final descent
        return draw.delay + length / cruise + 1.0

    def end_trial(self, success: bool, assisted: bool, task: str | None = None) -> None:
        """Count the trial (practice, fatigue); build trust after an assisted success."""
        name = task if task is not None else (self._task.name if self._task else None)
        if name is not None:
            self.trials_of[name] = self.trials_of.get(name, 0) + 1
            self.trials_done += 1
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
        cruise = self.draw.speed * self.interface.max_speed
        if self._style == "cautious":
            cruise *= cfg.cautious_speed
        goal = obs.target
        if not obs.grasped and (self._style != "direct" or self.draw.lateral != 0.0):
            goal = self._styled_goal(obs)
            if self._style == "cautious" and self._phase == 1:
                cruise *= cfg.cautious_speed  # the final descent is slower still
        err = goal - obs.ee
        dist = _length(err)
        if dist < 1e-9:
            return np.zeros(3)
        return err * (min(cruise, cfg.gain * dist) / dist)

    def _styled_goal(self, obs: Observation) -> np.ndarray:
        draw = self.draw
        if self._via is None:
            start, target = obs.ee, obs.target
            if self._style == "cautious":  # above the target first
                self._via = target + np.array([0.0, 0.0, draw.via_height])
            else:  # arc (or a direct path bent sideways): via a point half way
                mid = 0.5 * (start + target)
                if self._style == "arc":
                    mid[2] = max(start[2], target[2]) + draw.via_height
                self._via = mid
            if draw.lateral != 0.0:
                self._via = self._via + draw.lateral * _sideways(target - start)
        if self._phase == 0:
            to_via = _length(self._via - obs.ee)
            horizontal_left = _length((obs.target - obs.ee)[:2])
            via_left = _length((obs.target - self._via)[:2])
            if to_via < 0.03 or (self._style != "cautious" and horizontal_left < via_left):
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
        if obs.t < self._start:  # still reacting to (or hesitating at) the trial's start
            return IDLE
        wanted = self.wanted_velocity(seen)
        self._mode_time += CONTROL_DT
        if self._pushing:
            if self._mode_time >= self._probe_after:
                self._pushing, self._mode_time, self._disagree = False, 0.0, 0.0
                self._probe_helped = False
        elif self._mode_time > self.draw.delay:  # what it sees now happened after letting go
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
