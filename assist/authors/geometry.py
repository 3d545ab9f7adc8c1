"""Geometry of the authors' recipe: the Panda's hand position, and their deformation.

:func:`hand_position` is the Panda's forward kinematics by its published
(modified Denavit-Hartenberg) parameters, the hand 0.2105 m beyond joint 7 as in
the authors' scripts, in the arm's base frame. The authors' discriminator and
Bayes read end-effector positions; the learned assistant computes them from
joint positions itself, so it needs no simulator.

:func:`impulse_profile` and :func:`deform` are the authors' negatives: a
minimum-acceleration deformation of a piece of trajectory, driven by an impulse
at its first waypoint. With ``A`` the (n+2, n) second-difference matrix, the
waypoint offsets are ``(A^T A)^-1 e_1 tau`` per joint; the piece's last waypoint
stays where it was.
"""

from __future__ import annotations

import math

import numpy as np

# (a [m], d [m], alpha [rad]) of each joint, modified DH (Craig), then the hand.
_DH = (
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -math.pi / 2),
    (0.0, 0.316, math.pi / 2),
    (0.0825, 0.0, math.pi / 2),
    (-0.0825, 0.384, -math.pi / 2),
    (0.0, 0.0, math.pi / 2),
    (0.088, 0.0, math.pi / 2),
)
HAND = 0.2105
"""Distance from joint 7's frame to the hand's point along its axis [m] (flange + hand)."""


def _link(a: float, d: float, alpha: float, theta: np.ndarray) -> np.ndarray:
    """Transforms (N, 4, 4) of one modified-DH link for the angles ``theta`` (N,)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    out = np.zeros((len(theta), 4, 4))
    out[:, 0, 0], out[:, 0, 1], out[:, 0, 3] = ct, -st, a
    out[:, 1, 0], out[:, 1, 1], out[:, 1, 2], out[:, 1, 3] = st * ca, ct * ca, -sa, -sa * d
    out[:, 2, 0], out[:, 2, 1], out[:, 2, 2], out[:, 2, 3] = st * sa, ct * sa, ca, ca * d
    out[:, 3, 3] = 1.0
    return out


def hand_position(q: np.ndarray) -> np.ndarray:
    """Hand positions [m] in the base frame of joint positions ``q`` (7,) or (N, 7) [rad]."""
    qs = np.atleast_2d(np.asarray(q, dtype=float))
    h = np.broadcast_to(np.eye(4), (len(qs), 4, 4)).copy()
    for j, (a, d, alpha) in enumerate(_DH):
        h = h @ _link(a, d, alpha, qs[:, j])
    point = h[:, :3, 3] + HAND * h[:, :3, 2]
    return point[0] if np.ndim(q) == 1 else point


def impulse_profile(n: int) -> np.ndarray:
    """Offsets (n,) of a unit impulse's minimum-acceleration deformation over ``n`` waypoints.

    The first column of ``(A^T A)^-1`` with ``A`` the (n+2, n) matrix of second
    differences (1, -2, 1 down each column).
    """
    a = np.zeros((n + 2, n))
    for i in range(n):
        a[i : i + 3, i] = (1.0, -2.0, 1.0)
    unit = np.zeros(n)
    unit[0] = 1.0
    return np.linalg.solve(a.T @ a, unit)


def deform(piece: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """``piece`` (n, 7) [rad] bent by the impulse ``tau`` (7,) [rad] at its first waypoint.

    Every waypoint but the last moves by the profile times ``tau``.
    """
    out = np.array(piece, dtype=float)
    n = len(out)
    if n < 2:
        return out
    out[: n - 1] += np.outer(impulse_profile(n)[: n - 1], tau)
    return out
