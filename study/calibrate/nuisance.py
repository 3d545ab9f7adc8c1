"""The motor parameters as nuisances of the rule: widening the rule's intervals by their intervals.

The rule is fitted by replay with the motor parameters fixed at their
estimates (:mod:`study.calibrate.rule`), but two of its parameters are seen
only through a product with a motor parameter, so an interval that ignores the
motor uncertainty is too narrow:

- ``impatience``: the participant is behind schedule when the progress lags
  ``t / (impatience * own_time)``, and ``own_time = delay + length / cruise + 1 s``
  (:meth:`~study.people.simulated.SimulatedParticipant.own_time`) depends on
  the fitted ``speed`` and ``delay``: the data tell ``impatience * own_time``.
- ``agree_speed``: the robot is fast enough when its speed is at least
  ``agree_speed`` times the wanted speed, which is ``speed`` times the top speed
  while cruising: the data tell ``agree_speed * speed``.

:func:`widen` keeps the told product fixed and moves the motor parameter over its
interval (every trial's own time at the interval's corners), which stretches the
rule parameter's interval by the ratios; the estimate itself does not move.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np

from study.calibrate.estimate import Estimate
from study.calibrate.streams import TrialStream
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.trial.tasks import get_task
from study.trial.teleop import InterfaceConfig, Observation


def _own_times(
    streams: Sequence[TrialStream], cfg: SimulatedConfig, interface: InterfaceConfig
) -> np.ndarray:
    model = SimulatedParticipant(cfg, interface)
    rng = np.random.default_rng(0)
    out = []
    for s in streams:
        model.reset(get_task(s.task), rng)
        first = Observation(
            0.0, s.ee[0], s.velocity[0], bool(s.grasped[0]), float(s.progress[0]), s.target[0]
        )
        out.append(model.own_time(first))
    return np.array(out)


def _stretch(est: Estimate, down: float, up: float, lo: float, hi: float) -> Estimate:
    """``est`` with its interval's ends multiplied by ``down`` and ``up`` (clipped to the range)."""
    low = max(lo, min(est.low, est.low * down))
    high = min(hi, max(est.high, est.high * up))
    note = (est.note + "; " if est.note else "") + "widened for the motor parameters"
    return replace(est, low=float(low), high=float(high), note=note)


def widen(
    rule: Mapping[str, Estimate],
    motor: Mapping[str, Estimate],
    streams: Sequence[TrialStream],
    cfg: SimulatedConfig,
    interface: InterfaceConfig,
    ranges: Mapping[str, tuple[float, float]],
) -> dict[str, Estimate]:
    """The rule's estimates with the intervals of ``impatience`` and ``agree_speed`` widened.

    Args:
        rule: The rule's estimates (fitted with the motor parameters at ``cfg``'s values).
        motor: The motor estimates (their intervals are used).
        streams: The trials.
        cfg: The fitted config (motor and rule).
        interface: The teleoperation interface.
        ranges: Each rule parameter's searched range (the widened interval stays inside).

    Returns:
        The estimates, the two widened (an impatience fitted as off stays as it is).
    """
    out = dict(rule)
    speed, delay = motor.get("speed"), motor.get("delay")
    if speed is None or not streams:
        return out
    if "agree_speed" in out:
        down = speed.value / max(speed.high, 1e-9)
        up = speed.value / max(speed.low, 1e-9)
        out["agree_speed"] = _stretch(out["agree_speed"], down, up, *ranges["agree_speed"])
    imp = out.get("impatience")
    if imp is not None and imp.value > 0 and delay is not None:
        here = _own_times(streams, cfg, interface)
        corners = [
            _own_times(streams, replace(cfg, speed=sp, delay=de), interface)
            for sp in (speed.low, speed.high)
            for de in (delay.low, delay.high)
            if sp > 0 and de >= 0
        ]
        ratios = np.array([c / here for c in corners]) if corners else np.ones((1, 1))
        out["impatience"] = _stretch(
            imp, float(1 / ratios.max()), float(1 / ratios.min()), *ranges["impatience"]
        )
    return out
