"""The damped least-squares inverse of the hand's Jacobian, from one 6x6 Cholesky factor.

:func:`robot.kinematics.damped_least_squares` writes the map with the thin SVD ``J = U S V^T``:
``a = V diag(s / (s^2 + lambda^2)) U^T t + (I - V diag(s^2 / (s^2 + lambda^2)) V^T) p`` for a
twist ``t`` and a null-space pull ``p``, with ``lambda^2 = d^2 max(0, 1 - (s_min / b)^2)``. The
same map is ``a = p + J^T (J J^T + lambda^2 I)^-1 (t - J p)``: one 6x6 solve for both terms, and
the SVD is only needed for ``s_min``, which matters only when ``s_min < b``. Whether it is, is
the question whether ``J J^T - b^2 I`` is positive definite, which a Cholesky factorization
answers (it fails exactly when an eigenvalue ``s_i^2 - b^2`` is not positive, up to rounding).
So away from a singularity a state costs two 6x6 factorizations instead of a 6x7 SVD; within
the band the singular values are computed as before. A rounding-level disagreement of the test
at ``s_min ~ b`` does not matter: there ``lambda^2`` is zero to rounding either way.
``tests/test_dls.py`` checks this form against the SVD form (random and near-singular).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dpotrf, dpotrs

from robot.kinematics import damped_least_squares

_EYE = np.eye(6)
_EYE.setflags(write=False)


class DampedInverse:
    """``J^T (J J^T + lambda^2 I)^-1`` of one Jacobian, factored once, applied to many twists.

    Args:
        jac: Jacobian (6, 7), linear rows [m/rad] then angular (not copied: do not change it).
        damping: Largest lambda, reached at a singularity.
        band: Smallest singular value [m/rad] below which damping starts.
    """

    def __init__(self, jac: np.ndarray, damping: float, band: float) -> None:
        self.jac, self.damping, self.band = jac, float(damping), float(band)
        gram = np.dot(jac, jac.T)
        # a NaN does not always fail potrf, but it always reaches the last pivot
        shifted, outside = dpotrf(gram - (self.band * self.band) * _EYE, lower=0, clean=0)
        if outside == 0 and shifted[5, 5] > 0.0:  # s_min > band: the exact pseudo-inverse
            self.lam2 = 0.0
        else:
            s_min = float(np.linalg.svd(jac, compute_uv=False)[-1])
            self.lam2 = self.damping**2 * max(0.0, 1.0 - (s_min / self.band) ** 2)
            gram = gram + self.lam2 * _EYE
        factor, failed = dpotrf(gram, lower=0, clean=0)
        # None: J J^T + lambda^2 I is not positive definite (no damping on an exactly singular
        # Jacobian); the SVD form then answers as before (a non-finite Jacobian fails the SVD)
        self.factor: np.ndarray | None = None if failed or not factor[5, 5] > 0.0 else factor

    def solve(self, twist: np.ndarray, pull: np.ndarray | None) -> np.ndarray:
        """Joint velocity (7,) [rad/s] for ``twist`` (6,) plus ``pull`` (7,) in the null space.

        The same map as :func:`robot.kinematics.damped_least_squares` with this Jacobian,
        damping and band.
        """
        factor = self.factor
        if factor is None:
            return damped_least_squares(self.jac, twist, self.damping, self.band, pull)
        jac = self.jac
        rhs = twist if pull is None else twist - np.dot(jac, pull)
        y, _ = dpotrs(factor, rhs, lower=0)
        a: np.ndarray = np.dot(jac.T, y)
        return a if pull is None else a + pull
