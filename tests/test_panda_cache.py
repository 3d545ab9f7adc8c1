"""The arm's per-state caches: one simulator read per state, invalidated when the state changes.

The wrist's Jacobian is derived from the hand's since issue 15 (one rigid body after joint 7,
see :mod:`robot.reads`): it equals PyBullet's within :data:`DERIVED` instead of bit for bit.
"""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from robot.command import SafeCommand
from robot.errors import RobotError
from robot.kinematics import frame_from_com
from robot.model import EE_LINK, WRIST_LINK
from robot.panda import HOME_Q, Panda

CONFIGS = [HOME_Q, HOME_Q + np.array([0.3, 0.2, -0.2, 0.4, 0.1, -0.3, 0.2])]
DERIVED = 1e-12  # [m/rad]: the derived wrist Jacobian against PyBullet's


def _assert_jacobian(panda: Panda, name: str, link: int) -> None:
    fresh = _fresh_jacobian(panda, link)
    if name == "wrist":
        np.testing.assert_allclose(panda.jacobian(name), fresh, rtol=0.0, atol=DERIVED)
        # angular rows: the hand's own (PyBullet's two differ by rounding, 1e-16)
        np.testing.assert_array_equal(panda.jacobian(name)[3:], panda.jacobian("ee")[3:])
    else:
        np.testing.assert_array_equal(panda.jacobian(name), fresh)


def _fresh_jacobian(panda: Panda, link: int) -> np.ndarray:
    """The pre-issue-15 construction, straight from PyBullet."""
    lin, ang = pb.calculateJacobian(
        panda.body, link, [0.0] * 3, panda._positions, [0.0] * 9, [0.0] * 9,
        physicsClientId=panda.client,
    )  # fmt: skip
    return np.vstack([np.array(lin)[:, :7], np.array(ang)[:, :7]])


def _fresh_state(panda: Panda, link: int) -> tuple[object, ...]:
    return tuple(
        pb.getLinkState(
            panda.body, link, computeForwardKinematics=True, physicsClientId=panda.client
        )
    )


@pytest.mark.parametrize("q", CONFIGS, ids=range(len(CONFIGS)))
def test_cached_reads_equal_fresh_pybullet_reads_bit_for_bit(panda: Panda, q: np.ndarray) -> None:
    panda.reset(q)
    for name, link in (("ee", EE_LINK), ("wrist", WRIST_LINK)):
        jac = panda.jacobian(name)
        _assert_jacobian(panda, name, link)
        assert jac.flags.c_contiguous and not jac.flags.writeable
        assert panda.jacobian(name) is jac  # cached for the state
        # the one getLinkStates call gives what a getLinkState per link gave
        assert tuple(panda._link_state(link)) == _fresh_state(panda, link)


def test_the_cache_is_invalidated_when_the_state_changes(panda: Panda) -> None:
    panda.reset(CONFIGS[0])
    jac, ee, state = panda.jacobian("ee"), panda.point("ee"), panda.filter_state()
    panda.apply(SafeCommand.unfiltered(panda, np.full(7, 0.3)))
    assert panda.jacobian("ee") is not jac
    assert not np.array_equal(panda.jacobian("ee"), jac)
    _assert_jacobian(panda, "ee", EE_LINK)
    _assert_jacobian(panda, "wrist", WRIST_LINK)
    assert not np.array_equal(panda.point("ee"), ee)
    assert tuple(panda._link_state(WRIST_LINK)) == _fresh_state(panda, WRIST_LINK)
    assert not np.array_equal(panda.filter_state().heights, state.heights)
    panda.reset(CONFIGS[1])
    _assert_jacobian(panda, "wrist", WRIST_LINK)
    assert tuple(panda._link_state(EE_LINK)) == _fresh_state(panda, EE_LINK)


@pytest.mark.parametrize("q", CONFIGS, ids=range(len(CONFIGS)))
def test_filter_state_equals_the_old_construction(panda: Panda, q: np.ndarray) -> None:
    panda.reset(q)
    state = panda.filter_state(np.full(7, 0.1))
    heights, jac_z = np.empty(2), np.empty((2, 7))
    for k, (name, link) in enumerate((("ee", EE_LINK), ("wrist", WRIST_LINK))):
        s = _fresh_state(panda, link)
        heights[k] = frame_from_com(s[0], s[1], panda._com_offsets[name])[2] - panda.table_z
        jac_z[k] = _fresh_jacobian(panda, link)[2]
    np.testing.assert_array_equal(state.heights, heights)
    np.testing.assert_array_equal(state.jac_z[0], jac_z[0])
    np.testing.assert_allclose(state.jac_z[1], jac_z[1], rtol=0.0, atol=DERIVED)  # derived
    np.testing.assert_array_equal(state.q, panda.q)
    assert state.heights.dtype == np.float64 and state.jac_z.shape == (2, 7)


def test_point_is_cached_per_state_and_handed_out_as_a_copy(panda: Panda) -> None:
    panda.reset(CONFIGS[1])
    s = _fresh_state(panda, EE_LINK)
    expected = frame_from_com(s[0], s[1], panda._com_offsets["ee"])
    first = panda.point("ee")
    np.testing.assert_array_equal(first, expected)
    first[:] = 0.0  # a caller's change does not reach the cache
    np.testing.assert_array_equal(panda.point("ee"), expected)
    np.testing.assert_array_equal(panda.ee_pose()[0], expected)
    panda.apply(SafeCommand.unfiltered(panda, np.full(7, -0.3)))
    s = _fresh_state(panda, EE_LINK)
    np.testing.assert_array_equal(
        panda.point("ee"), frame_from_com(s[0], s[1], panda._com_offsets["ee"])
    )
    with pytest.raises(RobotError, match="unknown point"):
        panda.point("elbow")


def test_the_derived_wrist_jacobian_is_pybullets_at_random_configurations(panda: Panda) -> None:
    rng = np.random.default_rng(15)
    limits = panda.limits
    worst = 0.0
    for _ in range(300):
        panda.reset(rng.uniform(limits.q_min, limits.q_max))
        fresh = _fresh_jacobian(panda, WRIST_LINK)
        worst = max(worst, float(np.max(np.abs(panda.jacobian("wrist") - fresh))))
        # the wrist's frame origin, as PyBullet's Jacobian point, is 0.212 m up the hand's axis
        offset = panda._reads._shared["wrist"][1]
        np.testing.assert_allclose(offset, [0.0, 0.0, -0.212], atol=1e-12)
    assert worst <= DERIVED
