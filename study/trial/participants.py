"""Participants: simulated people with a personal style, and people at a device.

A simulated participant steers the end effector along its personal path for
the task (:data:`STYLES`), adds Gaussian noise to the joystick deflection, and
sees the world with a reaction delay. It does not push all the time: after
pushing for a while it lets go to see what the robot does on its own, keeps
its hand off while the robot moves the way it wants (direction and speed), and
pushes again when the robot does not. A probe that finds no help makes it wait
longer before the next one. With co-adaptation on, assisted successes build
trust, which widens what counts as "the way I want" and shortens the wait.
Before each trial it draws that trial's speed, reaction delay, path shape and
start hesitation, and practice and fatigue stretch its time
(:mod:`study.trial.variation`; all off by default).

Units: joystick deflection is a fraction of full deflection (1 = the
interface's top speed, :attr:`study.trial.teleop.InterfaceConfig.max_speed`), so
``sigma`` = 0.1 is Gaussian noise of 10 % of full deflection on each axis,
i.e. ``a_H ~ N(a*, sigma)`` in the paper's notation after the linear map.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from study.errors import StudyError
from study.trial.tasks import TASKS, Task
from study.trial.teleop import (
    IDLE,
    InputDevice,
    InterfaceConfig,
    JoystickCommand,
    Observation,
    Participant,
)
from study.trial.variation import COURSE, SPREADS, TrialDraw, draw_trial

STYLES = ("direct", "arc", "cautious")
"""Personal ways of doing a task: a straight line; rising over the table clutter
first; slowly, descending onto the target from above."""

CONTROL_DT = 0.02  # [s]; the participant counts time in control steps


@dataclass(frozen=True)
class SimulatedConfig:
    """Everything that makes one simulated participant (protocols set these).

    Attributes:
        style: Style for tasks not listed in ``styles``.
        styles: Style per task name.
        sigma: Standard deviation of the noise on each joystick axis [full deflection].
        deadband: Radial joystick deadband [full deflection]: smaller input reads as none.
        delay: Reaction delay [s]: decisions use what was seen this long ago.
        speed: Cruise deflection in (0, 1].
        gain: Approach gain [1/s]: the wanted speed is min(cruise, gain * distance).
        agree_cos: Smallest cosine between the robot's motion and the wanted one
            that counts as agreeing.
        agree_speed: Smallest share of the wanted speed that counts as progress.
        probe_after: Time pushing before letting go to watch the robot [s].
        probe_backoff: Factor on ``probe_after`` after a probe that found no help.
        probe_max: Longest time between probes [s].
        patience: Time the robot may disagree before the participant pushes again [s].
        arc_rise: ``arc``: height of the via point above the higher end of the path [m].
        cautious_speed: ``cautious``: factor on the cruise speed.
        cautious_height: ``cautious``: height above the target where the descent starts [m].
        trust_rate: Co-adaptation: share of the remaining trust gained per assisted success.
        trust_max: Largest trust in [0, 1).
        impatience: Slow help is accepted only while the task's progress keeps up
            with a schedule this many times as long as the participant's own time
            (path length over their cruise speed, plus a second: within 20 % of
            what they take alone in every style and task); behind it they
            push along. 0 turns it off (slow help is accepted until the timeout).
        speed_cv: Trial-to-trial spread of the cruise speed: SD of its log [1].
        delay_cv: Trial-to-trial spread of the reaction delay: SD of its log [1].
        via_sd: Trial-to-trial SD of the via point's height (arc, cautious) [m].
        lateral_sd: Trial-to-trial SD of the via point's sideways offset [m].
        hesitation: Mean extra wait before a trial's first input (exponential) [s].
        practice_gain: Power law of practice: the first trial of a task takes
            ``1 + practice_gain`` times the practised time [1].
        practice_rate: Its exponent: trial ``k`` of a task takes
            ``1 + practice_gain * k ** -practice_rate`` times as long [1].
        fatigue_onset: Trials of the session before fatigue sets in [trials].
        fatigue_rate: Fatigue: each trial after the onset adds this to the
            factor on the time needed [1/trial].
    """

    style: str = "direct"
    styles: Mapping[str, str] = field(default_factory=dict)
    sigma: float = 0.1
    deadband: float = 0.05
    delay: float = 0.2
    speed: float = 1.0
    gain: float = 2.0
    agree_cos: float = 0.8
    agree_speed: float = 0.5
    probe_after: float = 0.6
    probe_backoff: float = 2.0
    probe_max: float = 4.0
    patience: float = 0.1
    arc_rise: float = 0.12
    cautious_speed: float = 0.5
    cautious_height: float = 0.12
    trust_rate: float = 0.0
    trust_max: float = 0.6
    impatience: float = 1.5
    speed_cv: float = 0.0
    delay_cv: float = 0.0
    via_sd: float = 0.0
    lateral_sd: float = 0.0
    hesitation: float = 0.0
    practice_gain: float = 0.0
    practice_rate: float = 0.5
    fatigue_onset: float = 0.0
    fatigue_rate: float = 0.0

    def __post_init__(self) -> None:
        """Validate names and ranges."""
        for task, style in {"(default)": self.style, **dict(self.styles)}.items():
            if style not in STYLES:
                raise StudyError(f"unknown style {style!r} for {task} (known: {', '.join(STYLES)})")
        unknown = sorted(set(self.styles) - set(TASKS))
        if unknown:
            raise StudyError(
                f"styles given for unknown tasks {unknown} (known: {', '.join(TASKS)})"
            )
        checks = {
            "sigma": self.sigma >= 0,
            "deadband": 0 <= self.deadband < 1,
            "delay": self.delay >= 0,
            "speed": 0 < self.speed <= 1,
            "gain": self.gain > 0,
            "agree_cos": -1 <= self.agree_cos <= 1,
            "agree_speed": self.agree_speed >= 0,
            "probe_after": self.probe_after > 0,
            "probe_backoff": self.probe_backoff >= 1,
            "probe_max": self.probe_max >= self.probe_after,
            "patience": self.patience >= 0,
            "cautious_speed": 0 < self.cautious_speed <= 1,
            "trust_rate": 0 <= self.trust_rate <= 1,
            "trust_max": 0 <= self.trust_max < 1,
            "impatience": self.impatience == 0 or self.impatience >= 1,
            **{name: getattr(self, name) >= 0 for name in SPREADS + COURSE},
        }
        bad = [name for name, ok in checks.items() if not ok]
        if bad:
            raise StudyError(f"SimulatedConfig: out of range: {', '.join(bad)} ({self})")

    def style_for(self, task: str) -> str:
        """The style this participant uses for ``task``."""
        return self.styles.get(task, self.style)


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


class DeviceParticipant(Participant):
    """A person at an input device (joystick, keyboard, or a replayed log)."""

    def __init__(self, device: InputDevice) -> None:
        self.device = device

    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Nothing to prepare: the person knows the task."""

    def command(self, obs: Observation) -> JoystickCommand:
        """Read the device."""
        return self.device.read()
