"""Smooth deformations of recorded interactions: the discriminator's negatives.

The discriminator C(tau) learns to tell *seen* behaviour from *unseen* behaviour
(paper, "Return"). Unseen behaviour is made cheaply from what was seen: bend a
segment of a recorded path with a minimum-acceleration bump, make the human's
commands agree with the bent path, add noise, and sometimes replay it faster or
slower. Step pairing: ``a_h[k]`` was commanded at ``q[k]``, so that
``q[k + 1] ~ q[k] + dt * a_h[k]``; rows of ``a_h`` that are all zero are idle steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from assist.errors import AssistError

_JOINTS = 7


class DeformError(AssistError):
    """A deformation was asked of inputs or settings that cannot give one."""


@dataclass(frozen=True)
class DeformConfig:
    """Ranges the random deformation is drawn from (uniformly unless stated).

    Attributes:
        magnitude: Peak displacement range, Euclidean norm over joints [rad].
        segment: Deformed segment length range, as a fraction of the trajectory.
        noise: Standard deviation of Gaussian noise on active ``a_h`` rows [rad/s].
        warp: Time-warp speed factor range (> 1 replays faster).
        p_warp: Probability of applying a time warp.
        p_redirect: Probability that, instead of a bend, the person heads somewhere
            else from a random point on (see :func:`redirected`).
        p_shift: Probability that, instead, the whole interaction happens elsewhere:
            every joint position offset by one random vector of 1 to 3 times the
            ``magnitude`` range (the smoothest deformation there is).
    """

    magnitude: tuple[float, float] = (0.15, 0.6)
    segment: tuple[float, float] = (0.3, 1.0)
    noise: float = 0.05
    warp: tuple[float, float] = (0.6, 1.6)
    p_warp: float = 0.5
    p_redirect: float = 0.3
    p_shift: float = 0.15

    def __post_init__(self) -> None:
        """Reject empty, reversed or out-of-domain ranges."""
        checks = (
            ("magnitude", self.magnitude, 0.0, np.inf),
            ("segment", self.segment, 0.0, 1.0),
            ("warp", self.warp, 0.0, np.inf),
        )
        for name, (lo, hi), low, high in checks:
            if not (np.isfinite(lo) and np.isfinite(hi) and low < lo <= hi <= high):
                raise DeformError(
                    f"DeformConfig.{name} must satisfy {low} < lo <= hi <= {high}, got {(lo, hi)}"
                )
        if not (np.isfinite(self.noise) and self.noise >= 0):
            raise DeformError(f"DeformConfig.noise must be finite and >= 0, got {self.noise}")
        for name in ("p_warp", "p_redirect", "p_shift"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise DeformError(f"DeformConfig.{name} must be in [0, 1], got {value}")


def min_accel_shape(length: int) -> np.ndarray:
    """Minimum-acceleration deformation profile over ``length`` waypoints.

    The profile ``h`` is zero at both boundary waypoints and (implicitly) beyond
    them. Its free part ``x = h[1:-1]`` enters every second difference of the
    zero-padded profile through ``A``: the tridiagonal (1, -2, 1) matrix plus a
    boundary row at each end (the kinks where the bump joins the unchanged path),
    so ``A`` has ``length`` rows and ``length - 2`` columns. Minimizing
    ``|A x|^2`` subject to ``u . x = 1``, where ``u`` is a unit impulse at the
    centre (split over the two centre waypoints when ``length`` is even), gives
    by a Lagrange multiplier ``A^T A x = lam * u``, i.e. ``x ~ R u`` with
    ``R = (A^T A)^-1``. (``R @ ones`` would instead fix the bump's area; we fix
    the centre displacement because that is what a deformation's magnitude
    means.) The result is symmetric, positive inside and peaks at the centre.

    ``A^T A`` is the fourth difference (1, -4, 6, -4, 1) of the profile padded
    with two zeros at each end, so away from the impulse the profile is a cubic
    in the waypoint index (the discrete clamped beam under a centre load; see
    :func:`_beam`), evaluated in closed form in O(length): exactly (integers in
    float64) up to the one division by the peak for lengths up to about 10^4.

    Args:
        length: Number of waypoints, at least 3.

    Returns:
        Profile of shape (length,), zero at both ends, peak 1 at the centre.

    Raises:
        DeformError: If ``length < 3``.
    """
    if isinstance(length, bool) or not isinstance(length, int | np.integer) or length < 3:
        raise DeformError(f"min_accel_shape: length must be an integer >= 3, got {length!r}")
    beam = _beam(int(length))
    return beam / beam[(int(length) - 1) // 2]


def _beam(length: int) -> np.ndarray:
    """Four times the unnormalized profile of :func:`min_accel_shape` (integer-valued floats).

    With ``N = length - 1`` and ``m = N / 2``, the cubic that vanishes at the
    padded waypoints -1 and 0 is ``P(i) = i (i + 1) (beta - alpha i)``; the
    profile is ``P(min(i, N - i))``. Symmetry across the impulse needs
    ``P(m + s) = P(m - s)``, with ``s = 1`` for odd ``length`` (one impulse at
    ``m``) and ``s = 1/2`` for even (the pair ``m -+ 1/2``), which holds for
    ``alpha = 2m + 1`` and ``beta = 3 m^2 + 2 m + s^2``. Every fourth difference
    away from the impulse is then zero and the two at it are equal (tested
    exactly). ``4 P`` is an integer, below 2^53 (so exact in float64) for lengths
    up to about 10^4; beyond that it is rounded like any float product.
    """
    n_1 = length - 1
    s2x4 = 4 if n_1 % 2 == 0 else 1
    i = np.arange(length, dtype=np.float64)
    left = np.minimum(i, n_1 - i)
    return left * (left + 1) * ((3 * n_1 * n_1 + 4 * n_1 + s2x4) - 4 * (n_1 + 1) * left)


def _check_q(q: np.ndarray, who: str) -> np.ndarray:
    q = np.array(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != _JOINTS:
        raise DeformError(f"{who}: q must have shape (T, {_JOINTS}), got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise DeformError(f"{who}: q must be finite")
    return q


def _check_pair(q: np.ndarray, a_h: np.ndarray, who: str, min_steps: int) -> tuple[np.ndarray, ...]:
    q = _check_q(q, who)
    a_h = np.array(a_h, dtype=np.float64)
    if a_h.shape != q.shape:
        raise DeformError(f"{who}: a_h must have the shape of q {q.shape}, got {a_h.shape}")
    if not np.all(np.isfinite(a_h)):
        raise DeformError(f"{who}: a_h must be finite")
    if len(q) < min_steps:
        raise DeformError(f"{who}: need at least {min_steps} steps, got {len(q)}")
    return q, a_h


def deform_segment(
    q: np.ndarray, start: int, length: int, direction: np.ndarray, magnitude: float
) -> np.ndarray:
    """Bend ``q`` on ``[start, start + length)`` by a minimum-acceleration bump.

    Args:
        q: Joint positions, shape (T, 7) [rad].
        start: First waypoint of the segment (left unchanged, as is the last).
        length: Segment length in waypoints, at least 3.
        direction: Direction of the displacement in joint space, shape (7,); any nonzero norm.
        magnitude: Euclidean norm of the peak displacement [rad].

    Returns:
        A new array ``q + shape (x) magnitude * unit(direction)`` on the segment.

    Raises:
        DeformError: On bad shapes, a segment outside ``q`` or a zero direction.
    """
    q = _check_q(q, "deform_segment")
    d = np.asarray(direction, dtype=np.float64)
    norm = float(np.linalg.norm(d)) if d.shape == (_JOINTS,) else 0.0
    if not (np.isfinite(norm) and norm > 0):
        raise DeformError(
            f"deform_segment: direction must be a finite nonzero ({_JOINTS},) vector, got {d!r}"
        )
    if not np.isfinite(magnitude):
        raise DeformError(f"deform_segment: magnitude must be finite, got {magnitude}")
    if not (0 <= start and start + length <= len(q)):
        raise DeformError(
            f"deform_segment: segment [{start}, {start + length}) outside [0, {len(q)})"
        )
    out = q.copy()
    out[start : start + length] += np.outer(min_accel_shape(length), (magnitude / norm) * d)
    return out


def time_warp(q: np.ndarray, a_h: np.ndarray, factor: float) -> tuple[np.ndarray, np.ndarray]:
    """Resample an interaction as if it had been performed ``factor`` times faster.

    The ``T`` steps become ``T' = round((T - 1) / factor) + 1`` (at least 2), spread
    evenly over the same path so the first and last ``q`` are kept exactly; ``q``
    is interpolated linearly. A resampled ``a_h`` row is active iff its nearest
    source row is; it is interpolated when both neighbouring source rows are
    active, else copied from the nearest one, and scaled by the realized speed-up
    ``(T - 1) / (T' - 1)`` (equal to ``factor`` up to the rounding of ``T'``).

    Args:
        q: Joint positions, shape (T, 7) [rad], T >= 2.
        a_h: Human joint-velocity commands, shape (T, 7) [rad/s].
        factor: Speed factor, > 0 (> 1 gives fewer steps).

    Returns:
        New ``(q, a_h)``, each of shape (T', 7).

    Raises:
        DeformError: On bad shapes, fewer than 2 steps or a non-positive factor.
    """
    q, a_h = _check_pair(q, a_h, "time_warp", 2)
    if not (np.isfinite(factor) and factor > 0):
        raise DeformError(f"time_warp: factor must be finite and > 0, got {factor}")
    t = len(q)
    t_new = max(2, int(round((t - 1) / factor)) + 1)
    speedup = (t - 1) / (t_new - 1)
    s = np.minimum(np.arange(t_new) * speedup, t - 1.0)
    s[-1] = t - 1.0
    lo = np.minimum(np.floor(s).astype(int), t - 2)
    w = (s - lo)[:, None]
    nearest = np.rint(s).astype(int)
    active = np.any(a_h != 0.0, axis=1)
    q_new = (1.0 - w) * q[lo] + w * q[lo + 1]
    both = (active[lo] & active[lo + 1])[:, None]
    a_new = np.where(both, (1.0 - w) * a_h[lo] + w * a_h[lo + 1], a_h[nearest]) * speedup
    return q_new, a_new


def redirected(
    q: np.ndarray, a_h: np.ndarray, switch: int, direction: np.ndarray, dt: float = 0.02
) -> tuple[np.ndarray, np.ndarray]:
    """The interaction up to ``switch``, then the person pushing along ``direction`` instead.

    From step ``switch`` on, every active command keeps its speed but points along
    the unit ``direction``, and the joint positions follow those commands
    (``q[k+1] = q[k] + dt a[k]``); idle rows stay idle. It stands for the person
    starting like a seen interaction and then doing something new.

    Args:
        q: Joint positions, shape (T, 7) [rad].
        a_h: Human commands, shape (T, 7) [rad/s].
        switch: First redirected step, in [0, T).
        direction: Direction of the new commands (7,), any non-zero length.
        dt: Control period [s].
    """
    q, a_h = _check_pair(q, a_h, "redirected", 2)
    if not 0 <= switch < len(q):
        raise DeformError(f"redirected: switch must be in [0, {len(q)}), got {switch}")
    d = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(d))
    if d.shape != (_JOINTS,) or not np.isfinite(norm) or norm == 0.0:
        raise DeformError(f"redirected: direction must be a finite non-zero (7,) vector, got {d}")
    a_new = a_h.copy()
    tail = a_new[switch:]
    tail[:] = np.linalg.norm(tail, axis=1, keepdims=True) * (d / norm)
    q_new = q.copy()
    # q[k + 1] = q[k] + dt a[k] from the switch on: a sequential running sum (np.cumsum
    # adds in order), the step-by-step recursion's values bit for bit (tested)
    steps = np.concatenate([q_new[switch : switch + 1], dt * a_new[switch:-1]])
    q_new[switch:] = np.cumsum(steps, axis=0)
    return q_new, a_new


def deformed(
    q: np.ndarray,
    a_h: np.ndarray,
    rng: np.random.Generator,
    config: DeformConfig = DeformConfig(),
    dt: float = 0.02,
) -> tuple[np.ndarray, np.ndarray]:
    """Make one negative example from a recorded interaction (see :func:`deformed_onset`)."""
    q_new, a_new, _ = deformed_onset(q, a_h, rng, config, dt)
    return q_new, a_new


def deformed_onset(
    q: np.ndarray,
    a_h: np.ndarray,
    rng: np.random.Generator,
    config: DeformConfig = DeformConfig(),
    dt: float = 0.02,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Make one negative example and say from which step on it differs from the original.

    With probability ``config.p_redirect`` the person heads somewhere else from a
    random point on (:func:`redirected`); with probability ``config.p_shift`` the
    whole interaction is offset in joint space. Otherwise: draws a segment, a direction
    (uniform on the sphere) and a magnitude, bends ``q``, and adds the bend's own
    velocity (forward difference / ``dt``) to the active ``a_h`` rows. Gaussian
    noise goes on the active rows from the onset on; then with probability
    ``config.p_warp`` the result is time-warped (which changes every step, so the
    onset becomes 0). Idle rows stay exactly zero; the inputs are not touched.

    Steps before the onset are the recorded behaviour itself: a discriminator
    should not learn to call them unseen.

    Args:
        q: Joint positions, shape (T, 7) [rad], T >= 4.
        a_h: Human joint-velocity commands, shape (T, 7) [rad/s].
        rng: Source of every random draw.
        config: Ranges to draw from.
        dt: Control period [s].

    Returns:
        New ``(q, a_h)`` of shape (T', 7), ``T' == T`` unless warped, and the onset.

    Raises:
        DeformError: On bad shapes, fewer than 4 steps or a non-positive ``dt``.
    """
    q, a_h = _check_pair(q, a_h, "deformed", 4)
    if not (np.isfinite(dt) and dt > 0):
        raise DeformError(f"deformed: dt must be finite and > 0, got {dt}")
    t = len(q)
    pick = rng.random()
    if pick < config.p_redirect:
        onset = int(rng.integers(0, max(1, int(0.7 * t))))
        q_new, a_new = redirected(q, a_h, onset, rng.standard_normal(_JOINTS), dt)
    elif pick < config.p_redirect + config.p_shift:
        onset = 0
        offset = rng.standard_normal(_JOINTS)
        offset *= rng.uniform(*config.magnitude) * rng.uniform(1.0, 3.0) / np.linalg.norm(offset)
        q_new, a_new = q + offset, a_h.copy()
    else:
        length = int(np.clip(round(rng.uniform(*config.segment) * t), 3, t))
        onset = int(rng.integers(0, t - length + 1))
        direction = rng.standard_normal(_JOINTS)
        magnitude = rng.uniform(*config.magnitude)
        bend = deform_segment(np.zeros_like(q), onset, length, direction, magnitude)
        velocity = np.zeros_like(q)
        velocity[:-1] = np.diff(bend, axis=0) / dt
        active = np.any(a_h != 0.0, axis=1)
        a_new = a_h.copy()
        a_new[active] += velocity[active]
        q_new = q + bend
    later = np.any(a_new != 0.0, axis=1)
    later[:onset] = False
    a_new[later] += rng.normal(0.0, config.noise, size=(int(later.sum()), _JOINTS))
    if rng.random() < config.p_warp:
        q_w, a_w = time_warp(q_new, a_new, rng.uniform(*config.warp))
        return q_w, a_w, 0
    return q_new, a_new, onset


def negatives_with_onset(
    interactions: Sequence[tuple[np.ndarray, np.ndarray]],
    n: int,
    rng: np.random.Generator,
    config: DeformConfig = DeformConfig(),
    dt: float = 0.02,
) -> list[tuple[np.ndarray, np.ndarray, int]]:
    """Make ``n`` negatives, each from an interaction drawn uniformly at random.

    Args:
        interactions: Recorded ``(q, a_h)`` pairs, shapes (T_i, 7).
        n: Number of negatives, >= 0.
        rng: Source of every random draw.
        config: Ranges to draw from.
        dt: Control period [s].

    Returns:
        ``n`` new ``(q, a_h, onset)`` triples (the onset: :func:`deformed_onset`).

    Raises:
        DeformError: If ``n < 0``, or ``n > 0`` with no interactions, or as :func:`deformed`.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise DeformError(f"negatives: n must be an integer >= 0, got {n!r}")
    if n > 0 and len(interactions) == 0:
        raise DeformError("negatives: no interactions to deform")
    picks = rng.integers(0, max(len(interactions), 1), size=n)
    return [deformed_onset(*interactions[int(i)], rng, config, dt) for i in picks]
