"""The arm's per-state caches: one simulator read per state, invalidated when the state changes."""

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
        np.testing.assert_array_equal(jac, _fresh_jacobian(panda, link))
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
    np.testing.assert_array_equal(panda.jacobian("ee"), _fresh_jacobian(panda, EE_LINK))
    np.testing.assert_array_equal(panda.jacobian("wrist"), _fresh_jacobian(panda, WRIST_LINK))
    assert not np.array_equal(panda.point("ee"), ee)
    assert tuple(panda._link_state(WRIST_LINK)) == _fresh_state(panda, WRIST_LINK)
    assert not np.array_equal(panda.filter_state().heights, state.heights)
    panda.reset(CONFIGS[1])
    np.testing.assert_array_equal(panda.jacobian("wrist"), _fresh_jacobian(panda, WRIST_LINK))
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
    np.testing.assert_array_equal(state.jac_z, jac_z)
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
