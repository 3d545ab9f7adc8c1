"""The Cholesky form of the damped least-squares map against the SVD form it replaced (issue 15).

The SVD form (:func:`robot.kinematics.damped_least_squares`) is the oracle: on random Jacobians,
on Jacobians with a singular value inside, at and just outside the damping band and at an exact
singularity, :class:`robot.dls.DampedInverse` gives its numbers within 1e-10 relative, the
null-space pull included.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot.dls import DampedInverse
from robot.kinematics import damped_least_squares
from robot.model import HOME_Q, SINGULAR_BAND
from robot.panda import Panda

BAND, DAMPING = SINGULAR_BAND, 0.05


def _jacobian(rng: np.random.Generator, s_min: float) -> np.ndarray:
    """A (6, 7) Jacobian with random singular vectors, singular values in [s_min, 2]."""
    u, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    v, _ = np.linalg.qr(rng.normal(size=(7, 7)))
    s = np.sort(rng.uniform(max(s_min, 0.3), 2.0, size=6))[::-1]
    s[-1] = s_min
    return np.asarray((u * s) @ v[:6])


def _close(new: np.ndarray, old: np.ndarray, rtol: float = 1e-10) -> None:
    assert np.max(np.abs(new - old)) <= rtol * max(1.0, float(np.max(np.abs(old))))


s_mins = st.one_of(
    st.floats(0.0, 2.0),  # anywhere
    st.floats(0.0, BAND),  # inside the band: damped
    st.sampled_from([0.0, 1e-12, 1e-6, BAND * (1 - 1e-9), BAND, BAND * (1 + 1e-9)]),
)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1), s_mins, st.booleans(), st.floats(0.01, 0.5))
def test_the_cholesky_form_is_the_svd_form(
    seed: int, s_min: float, with_pull: bool, damping: float
) -> None:
    rng = np.random.default_rng(seed)
    jac = _jacobian(rng, s_min)
    inverse = DampedInverse(jac, damping, BAND)
    for _ in range(2):  # one factor, several twists (the person's and the Bayes robot's)
        twist = rng.normal(size=6)
        pull = rng.normal(size=7) if with_pull else None
        new = inverse.solve(twist, pull)
        _close(new, damped_least_squares(jac, twist, damping, BAND, pull))


@pytest.mark.parametrize("s_min", [0.0, 0.5 * BAND, BAND * (1 - 1e-12), BAND * (1 + 1e-12), 1.0])
def test_damping_fades_in_below_the_band_only(s_min: float) -> None:
    jac = _jacobian(np.random.default_rng(3), s_min)
    inverse = DampedInverse(jac, DAMPING, BAND)
    expected = DAMPING**2 * max(0.0, 1.0 - (s_min / BAND) ** 2)
    assert inverse.lam2 == pytest.approx(expected, abs=1e-12)
    if s_min >= BAND:  # outside the band: the exact pseudo-inverse, J a = t
        twist = np.arange(6.0)
        np.testing.assert_allclose(jac @ inverse.solve(twist, None), twist, atol=1e-10)


def test_an_undamped_exact_singularity_falls_back_to_the_svd_form() -> None:
    jac = _jacobian(np.random.default_rng(4), 1.0)
    jac[5] = 0.0  # rank 5 exactly: J J^T has a zero pivot
    inverse = DampedInverse(jac, 0.0, BAND)
    assert inverse.factor is None
    twist, pull = np.ones(6), np.ones(7)
    with np.errstate(divide="ignore", invalid="ignore"):
        np.testing.assert_array_equal(
            inverse.solve(twist, pull), damped_least_squares(jac, twist, 0.0, BAND, pull)
        )


def test_a_non_finite_jacobian_is_refused_as_the_svd_form_refused_it() -> None:
    jac = _jacobian(np.random.default_rng(5), 1.0)
    jac[2, 3] = np.nan
    with pytest.raises(np.linalg.LinAlgError):
        DampedInverse(jac, DAMPING, BAND)


def test_panda_cartesian_to_joint_is_the_svd_form_and_shares_the_factor(panda: Panda) -> None:
    rng = np.random.default_rng(6)
    limits = panda.limits
    for _ in range(40):
        panda.reset(rng.uniform(limits.q_min, limits.q_max))
        v = rng.normal(size=3) * 0.1
        a = panda.cartesian_to_joint(v, posture_gain=0.5, orientation=panda.home_orientation)
        inverse = panda._reads.damped_inverse(0.05, BAND)
        assert panda.cartesian_to_joint(v) is not a  # a second command, same factor
        assert panda._reads.damped_inverse(0.05, BAND) is inverse
        twist = np.concatenate([v, 2.0 * panda.orientation_error(panda.home_orientation)])
        old = damped_least_squares(
            panda.jacobian("ee"), twist, 0.05, BAND, 0.5 * (HOME_Q - panda.q)
        )
        _close(a, old)
