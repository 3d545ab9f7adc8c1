"""The participant model's intended joystick deflection along a recorded trial, vectorized.

:meth:`study.people.simulated.SimulatedParticipant.wanted_velocity` seen
through a reaction lag: at step ``k >= lag`` the participant wants the
velocity that steers from the hand position seen ``lag`` steps before towards
its style's goal (the target, or a via point first: above the path for ``arc``,
above the target for ``cautious``), at ``min(cruise, gain * distance)``. The
via point and the switch from it to the target depend only on the seen
positions, so for a given style and lag the goal and the cruise factor of every
step are fixed (:func:`geometry`) and the deflection is a cheap function of
``speed`` and ``gain`` (:meth:`Geometry.deflection`), which the likelihood
of :mod:`study.calibrate.motor` evaluates many times.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from study.calibrate.streams import TrialStream
from study.people.config import SimulatedConfig


@dataclass(frozen=True)
class Geometry:
    """Intended directions of the steps a likelihood uses, for one style and lag.

    Attributes:
        direction: Unit vector from the seen hand towards the goal, shape (m, 3)
            (zero where the hand is on the goal).
        distance: Distance to the goal [m], shape (m,).
        cruise: Factor on the cruise deflection ``speed`` (1, or the cautious style's), (m,).
        u: The recorded commands of those steps, shape (m, 3).
        max_speed: The interface's top speed [m/s].
    """

    direction: np.ndarray
    distance: np.ndarray
    cruise: np.ndarray
    u: np.ndarray
    max_speed: float

    def deflection(self, speed: float, gain: float) -> np.ndarray:
        """The intended deflection of each step, shape (m, 3) [full deflection]."""
        size = np.minimum(speed * self.cruise, gain * self.distance / self.max_speed)
        return self.direction * size[:, None]


def _goals(
    stream: TrialStream, style: str, lag: int, cfg: SimulatedConfig
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seen hand positions, goals and cruise factors of the steps ``k >= lag``."""
    n = stream.n
    seen = np.arange(lag, n) - lag
    ee, target, held = stream.ee[seen], stream.target[seen], stream.grasped[seen]
    factor = np.ones(len(seen))
    if style == "cautious":
        factor *= cfg.cautious_speed
    if style == "direct" or len(seen) == 0:
        return ee, target, factor
    start, aim = ee[0], target[0]
    if style == "arc":
        via = 0.5 * (start + aim)
        via[2] = max(start[2], aim[2]) + cfg.arc_rise
    else:
        via = aim + np.array([0.0, 0.0, cfg.cautious_height])
    to_via = np.linalg.norm(via[None, :] - ee, axis=1)
    switch = to_via < 0.03
    if style == "arc":
        left = np.linalg.norm((target - ee)[:, :2], axis=1)
        via_left = np.linalg.norm((target - via[None, :])[:, :2], axis=1)
        switch |= left < via_left
    switch &= ~held
    phase1 = np.cumsum(switch) > 0
    goal = np.where((phase1 | held)[:, None], target, via[None, :])
    if style == "cautious":
        factor = np.where(phase1 & ~held, factor * cfg.cautious_speed, factor)
    return ee, goal, factor


def geometry(
    streams: Sequence[TrialStream],
    style: str,
    lag: int,
    cfg: SimulatedConfig,
    max_speed: float,
) -> Geometry | None:
    """The active steps of ``streams`` (from ``lag`` on) with their intended directions.

    Args:
        streams: The trials.
        style: The style (``direct``, ``arc`` or ``cautious``).
        lag: Reaction lag [control steps].
        cfg: The style's shape parameters (``arc_rise``, ``cautious_*``).
        max_speed: The interface's top speed [m/s].

    Returns:
        The geometry, or None if a trial has input before ``lag`` (the lag is
        longer than this participant's reaction: impossible under the model).
    """
    parts: list[tuple[np.ndarray, ...]] = []
    for s in streams:
        active = s.active
        if np.any(active[:lag]):
            return None
        ee, goal, factor = _goals(s, style, lag, cfg)
        keep = active[lag:]
        err = (goal - ee)[keep]
        dist = np.linalg.norm(err, axis=1)
        unit = np.divide(err, dist[:, None], out=np.zeros_like(err), where=dist[:, None] > 1e-9)
        parts.append((unit, dist, factor[keep], s.u[lag:][keep]))
    if not parts:
        return Geometry(np.zeros((0, 3)), np.zeros(0), np.zeros(0), np.zeros((0, 3)), max_speed)
    d, r, c, u = (np.concatenate(p) for p in zip(*parts, strict=True))
    return Geometry(d, r, c, u, max_speed)


def short_idle(active: np.ndarray, lag: int, longest: int = 2) -> np.ndarray:
    """Idle steps in runs of at most ``longest`` between active steps (the deadband's drops).

    A hand taken off to watch the robot stays off for at least the reaction
    delay plus the patience; runs this short are read as input inside the deadband.
    """
    idle = ~active
    out = np.zeros_like(idle)
    k, n = lag, len(active)
    while k < n:
        if idle[k]:
            j = k
            while j < n and idle[j]:
                j += 1
            if k > lag and j < n and j - k <= longest and active[k - 1]:
                out[k:j] = True
            k = j
        else:
            k += 1
    return out


def intended_at(
    stream: TrialStream,
    style: str,
    lag: int,
    cfg: SimulatedConfig,
    max_speed: float,
    steps: np.ndarray,
) -> np.ndarray:
    """Intended deflection at the given steps (each ``>= lag``), shape (len(steps), 3)."""
    ee, goal, factor = _goals(stream, style, lag, cfg)
    idx = np.asarray(steps, dtype=int) - lag
    err = (goal - ee)[idx]
    dist = np.linalg.norm(err, axis=1)
    unit = np.divide(err, dist[:, None], out=np.zeros_like(err), where=dist[:, None] > 1e-9)
    size = np.minimum(cfg.speed * factor[idx], cfg.gain * dist / max_speed)
    return unit * size[:, None]
