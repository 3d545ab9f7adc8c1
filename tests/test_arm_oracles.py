"""Oracles for the arm's cheaper work of issue 15 (per-step arithmetic, loading), bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from robot.command import SafeCommand
from robot.errors import RobotError
from robot.kinematics import frame_from_com, rotate, rotation_error
from robot.panda import Panda
from robot.scene import Scene

vec3 = st.lists(st.floats(-10.0, 10.0), min_size=3, max_size=3)
quats = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: sum(x * x for x in q) > 1e-3
)


def _unit(q: list[float]) -> tuple[float, ...]:
    n = math.sqrt(sum(x * x for x in q))
    return tuple(x / n for x in q)


def _old_rotation_error(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The pre-issue-15 evaluation: the same formula on numpy scalars."""
    cx, cy, cz, cw = current
    tx, ty, tz, tw = target
    x = -tw * cx + tx * cw - ty * cz + tz * cy
    y = -tw * cy + ty * cw - tz * cx + tx * cz
    z = -tw * cz + tz * cw - tx * cy + ty * cx
    w = tw * cw + tx * cx + ty * cy + tz * cz
    if w < 0:
        x, y, z, w = -x, -y, -z, -w
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-12:
        return np.zeros(3)
    return np.array([x, y, z]) * (2.0 * math.atan2(s, w) / s)


@given(quats, quats)
def test_rotation_error_on_floats_is_the_numpy_scalar_evaluation_bit_for_bit(
    current: list[float], target: list[float]
) -> None:
    cur, tgt = np.array(_unit(current)), np.array(_unit(target))
    old = _old_rotation_error(cur, tgt)
    for c, t in ((cur, tgt), (tuple(cur.tolist()), tgt), (cur, tuple(tgt.tolist()))):
        np.testing.assert_array_equal(rotation_error(c, t), old)


def test_orientation_error_is_kept_per_state_and_target(panda: Panda) -> None:
    rng = np.random.default_rng(7)
    for _ in range(10):
        panda.reset(rng.uniform(panda.limits.q_min, panda.limits.q_max))
        for target in (panda.home_orientation, np.array(_unit(list(rng.normal(size=4))))):
            fresh = rotation_error(panda._link_state(11)[1], target)
            np.testing.assert_array_equal(panda.orientation_error(target), fresh)
            got = panda.orientation_error(target)
            got[:] = 9.0  # a copy: the cache is untouched
            np.testing.assert_array_equal(panda.orientation_error(target), fresh)


def _old_rotate(quat: tuple[float, ...], v: list[float]) -> np.ndarray:
    """The pre-issue-15 :func:`rotate` (the same expressions, built as an array)."""
    x, y, z, w = quat
    vx, vy, vz = v
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return np.array(
        [
            vx + w * tx + (y * tz - z * ty),
            vy + w * ty + (z * tx - x * tz),
            vz + w * tz + (x * ty - y * tx),
        ]
    )


@given(quats, vec3, vec3)
def test_frame_from_com_on_floats_is_the_old_array_sum_bit_for_bit(
    quat: list[float], pos: list[float], offset: list[float]
) -> None:
    unit = _unit(quat)
    old = np.asarray(tuple(pos), dtype=float) + _old_rotate(unit, offset)
    np.testing.assert_array_equal(frame_from_com(tuple(pos), unit, offset), old)
    np.testing.assert_array_equal(frame_from_com(np.array(pos), unit, offset), old)
    np.testing.assert_array_equal(rotate(unit, offset), _old_rotate(unit, offset))


def test_an_arm_without_visual_meshes_has_the_same_physics_bit_for_bit() -> None:
    rng = np.random.default_rng(8)
    with Scene() as seen, Scene(visuals=False) as blind:
        for arm in (seen.panda, blind.panda):
            arm.reset(arm.q + 0.2)
        for _ in range(150):
            a = SafeCommand.unfiltered(seen.panda, rng.uniform(-0.8, 0.8, size=7))
            seen.panda.apply(a)
            blind.panda.apply(a)
        np.testing.assert_array_equal(blind.panda.q, seen.panda.q)
        np.testing.assert_array_equal(blind.panda.dq, seen.panda.dq)
        np.testing.assert_array_equal(blind.panda.jacobian("wrist"), seen.panda.jacobian("wrist"))
        np.testing.assert_array_equal(
            blind.part("drawer").reach_point(), seen.part("drawer").reach_point()
        )
    with pytest.raises(RobotError, match="headless"):
        Panda(gui=True, visuals=False)
