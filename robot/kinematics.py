"""Pure kinematics helpers of the arm: frames, orientation error, damped least squares.

No PyBullet here: :class:`robot.panda.Panda` reads the simulator and hands plain numbers in.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from robot.checks import real_array


def as_vector(x: object, n: int, name: str) -> np.ndarray:
    """Return ``x`` as a float vector of length ``n`` or raise :class:`ShapeError`.

    Real numbers only (see :func:`robot.checks.real_array`).
    """
    return real_array(x, name, (n,))


def rotated(quat: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    """:func:`rotate` as three Python floats (the same operations)."""
    x, y, z, w = quat
    vx, vy, vz = v
    # t = 2 (u x v), v' = v + w t + u x t, written out: np.cross costs 20x more here.
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


def rotate(quat: Sequence[float], v: Sequence[float]) -> np.ndarray:
    """Rotate ``v`` by the unit quaternion ``quat`` (x, y, z, w)."""
    return np.array(rotated(quat, v))


def frame_from_com(
    com_pos: Sequence[float], com_orn: Sequence[float], origin_in_com: Sequence[float]
) -> np.ndarray:
    """World position of a link frame's origin from its centre-of-mass pose.

    ``com_pos + rotate(com_orn, origin_in_com)``, added on Python floats (the same numbers as
    the array sum: ``tests/test_arm_oracles.py``).
    """
    px, py, pz = com_pos
    rx, ry, rz = rotated(com_orn, origin_in_com)
    return np.array([float(px) + rx, float(py) + ry, float(pz) + rz])


def com_height(
    com_pos: Sequence[float], com_orn: Sequence[float], origin_in_com: Sequence[float]
) -> float:
    """The z of :func:`frame_from_com` (bit for bit: the same operations on Python floats)."""
    x, y, z, w = com_orn
    vx, vy, vz = origin_in_com
    tx, ty = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return float(com_pos[2]) + (vz + w * tz + (x * ty - y * tx))


def rotation_error(
    current: Sequence[float] | np.ndarray, target: Sequence[float] | np.ndarray
) -> np.ndarray:
    """Rotation vector [rad] that turns orientation ``current`` into ``target`` (x, y, z, w)."""
    # Python floats: numpy scalars would give the same numbers at twice the cost
    cx, cy, cz, cw = current.tolist() if isinstance(current, np.ndarray) else current
    tx, ty, tz, tw = target.tolist() if isinstance(target, np.ndarray) else target
    # err = target * conj(current), Hamilton product written out
    x = -tw * cx + tx * cw - ty * cz + tz * cy
    y = -tw * cy + ty * cw - tz * cx + tx * cz
    z = -tw * cz + tz * cw - tx * cy + ty * cx
    w = tw * cw + tx * cx + ty * cy + tz * cz
    if w < 0:  # the shorter way round
        x, y, z, w = -x, -y, -z, -w
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-12:
        return np.zeros(3)
    angle = 2.0 * math.atan2(s, w)
    return np.array([x, y, z]) * (angle / s)


def damped_least_squares(
    jac: np.ndarray,
    twist: np.ndarray,
    damping: float,
    band: float,
    pull: np.ndarray | None,
) -> np.ndarray:
    """Joint velocity ``J^T (J J^T + lambda^2 I)^-1 twist``, plus ``pull`` in the null space.

    With ``J = U S V^T`` the inverse is ``V diag(s / (s^2 + lambda^2)) U^T``. Damping fades in
    only near a singularity (smallest singular value below ``band``), so that elsewhere the map
    is the exact pseudo-inverse. The arm evaluates the same map with
    :class:`robot.dls.DampedInverse` (no full SVD per state); this form is its oracle and its
    fallback on an undamped exact singularity.

    Args:
        jac: Jacobian (6, 7), linear rows [m/rad] then angular.
        twist: End-effector twist (6,): [m/s] then [rad/s].
        damping: Largest lambda, reached at a singularity.
        band: Smallest singular value [m/rad] below which damping starts.
        pull: Joint velocity (7,) [rad/s] projected onto the null space (``I - J^+ J``) of the
            same damped inverse, or None.
    """
    u, sv, vt = np.linalg.svd(jac, full_matrices=False)
    lam2 = damping**2 * max(0.0, 1.0 - (float(sv[-1]) / band) ** 2)
    a = vt.T @ ((sv / (sv * sv + lam2)) * (u.T @ twist))
    if pull is not None:
        a = a + pull - vt.T @ ((sv * sv / (sv * sv + lam2)) * (vt @ pull))
    result: np.ndarray = a
    return result


def point_offset(base: np.ndarray, point: np.ndarray) -> np.ndarray:
    """World offset ``d`` [m] from ``base``'s Jacobian point to ``point``'s on one rigid body.

    Least squares of ``J_v(point) - J_v(base) = J_w x d`` over every column (3 unknowns, 21
    equations), from the two Jacobians (6, n) at one state; the angular rows must agree.
    """
    # J_w x d = -[d]x J_w = [J_w]x d per column: stack the columns' cross-product matrices
    wx, wy, wz = base[3:]
    zero = np.zeros_like(wx)
    rows = np.stack(
        [
            np.stack([zero, -wz, wy], axis=-1),
            np.stack([wz, zero, -wx], axis=-1),
            np.stack([-wy, wx, zero], axis=-1),
        ],
        axis=1,
    ).reshape(-1, 3)
    diff = (point[:3] - base[:3]).T.reshape(-1)
    offset: np.ndarray = np.linalg.lstsq(rows, diff, rcond=None)[0]
    return offset
