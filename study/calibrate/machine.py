"""The intervention rule as a fast state machine on a recording, with the recorded switches forced.

:meth:`study.people.simulated.SimulatedParticipant.command` decides, step by
step, whether the hand is on the joystick: push for ``probe_after``, let go,
watch (after the reaction delay) whether the robot moves the way wanted, push
again after ``patience`` of disagreement, back off after a probe that found no
help; trust (co-adaptation) loosens the test and shortens the wait. Given the
motor parameters, everything the rule looks at is fixed by the recording, so
:class:`Seen` precomputes it per trial once and :func:`count_mismatches` runs
the rule for one candidate in plain Python.

Teacher forcing: run open loop, a switch predicted one second late would
shift every later probe and the count would measure the shift, not the
rule. So at each step the count adds one when the rule's hand state differs
from the recording, and then the state follows the recording: a recorded
switch the rule did not make is made (with its effects: timers reset, the
backoff applied), a switch the rule made and the recording did not is undone
(the timers keep running, so a rule that wants to switch early keeps counting
until the recording switches); at a recorded switch the rule has not made,
the steps the rule would still have taken, left alone, are counted (up to
5 s). A switch off by ``m`` steps either way costs about ``m``.
With ``forced=False`` it runs open loop, exactly as the participant model does.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from study.calibrate.intended import intended_at
from study.calibrate.streams import TrialStream
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.trial.tasks import get_task
from study.trial.teleop import InterfaceConfig


@dataclass(frozen=True)
class Seen:
    """What the rule looks at in one trial, from the reaction lag on.

    Attributes:
        start: First step the participant reacts at (the first at or after the delay).
        lag: Steps between what is seen and the step it is seen at.
        want: Wanted speed per step [m/s].
        speed: Seen hand speed per step [m/s].
        cos: Cosine between the seen and the wanted motion (0 where either is 0).
        progress: Seen progress per step.
        t_seen: Time of the seen observation [s].
        own_time: The participant's own time for the trial [s].
        on: The recorded hand state per step (deadband drops count as on).
        success: Whether the trial succeeded.
        assisted: Whether it counts as assisted for trust.
    """

    start: int
    lag: int
    want: list[float]
    speed: list[float]
    cos: list[float]
    progress: list[float]
    t_seen: list[float]
    own_time: float
    on: list[bool]
    success: bool
    assisted: bool


def seen_of(
    stream: TrialStream,
    cfg: SimulatedConfig,
    interface: InterfaceConfig,
    lag: int,
    on: np.ndarray,
) -> Seen:
    """Precompute what the rule sees in ``stream`` for the motor parameters of ``cfg``."""
    n = stream.n
    steps = np.arange(lag, n)
    vmax = interface.max_speed
    wanted = intended_at(stream, cfg.style_for(stream.task), lag, cfg, vmax, steps) * vmax
    moved = stream.velocity[steps - lag] if len(steps) else np.zeros((0, 3))
    want = np.linalg.norm(wanted, axis=1)
    speed = np.linalg.norm(moved, axis=1)
    dot = np.sum(moved * wanted, axis=1)
    denom = speed * want
    cos = np.divide(dot, denom, out=np.zeros_like(dot), where=denom > 0)
    model = SimulatedParticipant(cfg, interface)
    model.reset(get_task(stream.task), np.random.default_rng(0))
    own = model.own_time(stream.observations()[0]) if n else 1.0
    start = next((k for k in range(n) if not k * stream.dt < cfg.delay), n)
    return Seen(
        start=max(start, lag),
        lag=lag,
        want=want.tolist(),
        speed=speed.tolist(),
        cos=cos.tolist(),
        progress=stream.progress[steps - lag].tolist(),
        t_seen=((steps - lag) * stream.dt).tolist(),
        own_time=float(own),
        on=[bool(v) for v in on],
        success=stream.success,
        assisted=stream.assisted,
    )


_State = tuple[bool, float, float, bool, float]
"""(pushing, time in mode [s], disagreement [s], probe helped, time before the next probe [s])."""

_HORIZON = 250
"""Steps a late switch is looked ahead for (5 s at 50 Hz)."""


class _Rule:
    """One candidate rule over one trial, with the trust the trial starts with."""

    def __init__(self, cfg: SimulatedConfig, tr: Seen, trust: float, dt: float) -> None:
        self.dt, self.tr = dt, tr
        self.delay, self.patience = cfg.delay, cfg.patience
        self.backoff, self.cap, self.imp = cfg.probe_backoff, cfg.probe_max, cfg.impatience
        self.after0 = cfg.probe_after * (1.0 - 0.5 * trust)
        self.cos_needed = cfg.agree_cos - trust * (cfg.agree_cos - 0.3)
        self.speed_needed = cfg.agree_speed * (1.0 - trust)
        self.schedule = cfg.impatience * tr.own_time

    def start(self) -> _State:
        return (True, 0.0, 0.0, False, self.after0)

    def step(self, state: _State, k: int) -> tuple[_State, bool]:
        """The state after step ``k`` (>= the trial's start) and whether it switched."""
        pushing, mode, disagree, helped, after = state
        mode += self.dt
        if pushing:
            if mode >= after:
                return (False, 0.0, 0.0, False, after), True
            return (True, mode, disagree, helped, after), False
        if mode <= self.delay:
            return (False, mode, disagree, helped, after), False
        tr, i = self.tr, k - self.tr.lag
        want = tr.want[i]
        if want < 0.005:
            agrees = True
        elif self.imp > 0 and tr.progress[i] < min(1.0, tr.t_seen[i] / self.schedule):
            agrees = False
        else:
            sp = tr.speed[i]
            agrees = not (sp < self.speed_needed * want or sp < 1e-9) and (
                tr.cos[i] >= self.cos_needed
            )
        if agrees:
            if not helped:
                helped, after = True, self.after0
            return (False, mode, 0.0, helped, after), False
        disagree += self.dt
        if disagree >= self.patience:
            if not helped:
                after = min(after * self.backoff, self.cap)
            return (True, 0.0, disagree, helped, after), True
        return (False, mode, disagree, helped, after), False

    def forced(self, state: _State, pushing: bool) -> _State:
        """The state after a switch the recording made and the rule did not."""
        _, _, disagree, helped, after = state
        if not pushing:
            return (False, 0.0, 0.0, False, after)
        if not helped:
            after = min(after * self.backoff, self.cap)
        return (True, 0.0, disagree, helped, after)

    def lateness(self, state: _State, k: int) -> int:
        """Steps after ``k`` until the rule, left alone, would switch (at most :data:`_HORIZON`)."""
        n = len(self.tr.on)
        for j in range(k + 1, min(n, k + 1 + _HORIZON)):
            state, switched = self.step(state, j)
            if switched:
                return j - k
        return min(n - 1 - k, _HORIZON)


def count_mismatches(
    trials: Sequence[Seen], cfg: SimulatedConfig, dt: float, *, forced: bool = True
) -> tuple[list[int], list[list[bool]]]:
    """Steps per trial where the rule's hand state differs from the recording, and its states.

    Args:
        trials: The trials in the order they ran.
        cfg: The candidate rule (with the fitted delay).
        dt: Control period [s].
        forced: Follow the recorded switches (see the module docstring); a
            switch the rule makes late costs the steps it would have taken.

    Returns:
        Mismatched steps per trial, and the rule's predicted hand state per step.
    """
    trust = 0.0
    counts, states = [], []
    for tr in trials:
        rule = _Rule(cfg, tr, trust, dt)
        state = rule.start()
        on = tr.on
        # The hand's first touch is the reaction (the delay's business), not a switch:
        # the rule starts there, and a first touch away from the delay costs the gap.
        first = next((k for k, v in enumerate(on) if v), len(on))
        begin = max(first, tr.start) if forced else tr.start
        wrong = abs(first - tr.start) if forced else sum(on[: tr.start])
        pred = [False] * len(on)
        for k in range(begin, len(on)):
            before = state
            state, switched = rule.step(state, k)
            rec = on[k]
            pred[k] = state[0]
            if state[0] == rec or not forced:
                continue
            wrong += 1
            if switched:  # undo: the timers keep running
                pushing, _, d0, h0, a0 = before
                state = (pushing, before[1] + dt, d0 if pushing else state[2], h0, a0)
            else:
                wrong += rule.lateness(state, k) - 1
                state = rule.forced(state, rec)
        counts.append(wrong)
        states.append(pred)
        if tr.success and tr.assisted and cfg.trust_rate > 0:
            trust += cfg.trust_rate * (cfg.trust_max - trust)
    return counts, states
