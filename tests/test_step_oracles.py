"""Oracles for the control step's cheaper arithmetic: each new form against the old, bit for bit.

The throughput work of issue 15 replaced numpy calls on tiny arrays by Python floats and reuses
values that did not change; every replacement must give the same numbers, so that a study records
the same steps as before. The old formulas are written out here as the reference.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support.assist_data import dataset

from assist.history import DECAYS, History, Normalizer, batch_features
from assist.networks import MLP, NumpyMLP
from assist.sari import SariAssistant, SariConfig
from robot.command import check_velocity
from robot.errors import RobotError
from robot.kinematics import com_height, frame_from_com
from robot.limits import JointLimits
from study.errors import StudyError
from study.people.simulated import _length
from study.trial.teleop import JoystickCommand

finite = st.floats(-10.0, 10.0, allow_nan=False)
vec3 = st.lists(finite, min_size=3, max_size=3)


@given(
    st.lists(finite, min_size=4, max_size=4).filter(lambda q: sum(x * x for x in q) > 1e-3),
    vec3,
    vec3,
)
def test_com_height_is_the_z_of_frame_from_com_bit_for_bit(
    quat: list[float], pos: list[float], offset: list[float]
) -> None:
    n = math.sqrt(sum(x * x for x in quat))
    unit = tuple(x / n for x in quat)
    assert com_height(tuple(pos), unit, offset) == frame_from_com(tuple(pos), unit, offset)[2]


def _old_check_velocity(v: np.ndarray, limits: JointLimits) -> bool:
    """The pre-issue-15 rule: finite and ``|v| - v_max <= 1e-9`` (True: accepted)."""
    if not np.all(np.isfinite(v)):
        return False
    return not bool(np.any(np.abs(v) - limits.v_max > 1e-9))


@settings(max_examples=300)
@given(
    st.lists(
        st.one_of(
            st.floats(-3.0, 3.0),
            st.sampled_from([2.175, -2.175, 2.175 + 1e-9, 2.61, math.nan, math.inf]),
        ),
        min_size=7,
        max_size=7,
    )
)
def test_check_velocity_accepts_exactly_what_the_old_rule_accepted(values: list[float]) -> None:
    limits = JointLimits()
    v = np.array(values)
    accepted = _old_check_velocity(v, limits)
    for form in (v, tuple(values)):  # an array, and a SafeCommand's tuple
        if accepted:
            check_velocity(form, limits)
        else:
            with pytest.raises(RobotError, match="command: "):
                check_velocity(form, limits)


def test_check_velocity_names_the_joint_over_its_limit() -> None:
    v = [0.0] * 7
    v[3] = 2.5
    with pytest.raises(RobotError, match="joint 3 at 2.5 rad/s"):
        check_velocity(tuple(v), JointLimits())


@given(st.lists(finite, min_size=1, max_size=7))
def test_length_is_numpy_norm_bit_for_bit(values: list[float]) -> None:
    v = np.array(values)
    assert _length(v) == float(np.linalg.norm(v))
    assert _length(v[:2]) == float(np.linalg.norm(v[:2]))


@given(st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3))
def test_joystick_command_clips_and_reads_active_as_before(values: list[float]) -> None:
    cmd = JoystickCommand(np.array(values))
    np.testing.assert_array_equal(cmd.translation, np.clip(np.array(values), -1.0, 1.0))
    assert cmd.active == bool(np.any(np.clip(np.array(values), -1, 1) != 0.0))
    assert not cmd.translation.flags.writeable


def test_joystick_command_still_refuses_non_finite_input() -> None:
    with pytest.raises(StudyError, match="finite"):
        JoystickCommand(np.array([0.0, math.nan, 0.0]))


def _old_mlp(net: NumpyMLP, x: np.ndarray) -> np.ndarray:
    h = x
    for i, (w, b) in enumerate(zip(net.weights, net.biases, strict=True)):
        h = h @ w + b
        if i < len(net.weights) - 1:
            h = np.tanh(h)
    return h


@pytest.mark.parametrize("shape", [(5,), (9, 5)])
def test_numpy_mlp_is_the_old_evaluation_bit_for_bit(shape: tuple[int, ...]) -> None:
    net = NumpyMLP(MLP([5, 16, 16, 3]))
    x = np.random.default_rng(0).normal(size=shape)
    before = x.copy()
    np.testing.assert_array_equal(net(x), _old_mlp(net, x))
    np.testing.assert_array_equal(x, before)  # the input is not touched


def _history_inputs(seed: int) -> tuple[Normalizer, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(60, 7))
    a = rng.normal(size=(60, 7))
    a[rng.random(60) < 0.4] = 0.0  # idle steps
    return Normalizer.fit(q, a), q, a


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_history_features_are_cached_until_an_input_step_and_match_the_batch(seed: int) -> None:
    norm, q, a = _history_inputs(seed)
    hist = History(norm)
    batch = batch_features(norm, q, a)
    decay = np.repeat(np.array(DECAYS), 14)
    state = np.zeros(len(decay))  # the old update, written out
    for k in range(len(q)):
        h = hist.features
        assert hist.features is h  # reading twice recomputes nothing
        np.testing.assert_allclose(h, batch[k], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(h[:-1], state)
        active = hist.update(q[k], a[k])
        assert active == bool(np.any(a[k] != 0.0))
        if active:
            x = np.tile(np.concatenate([norm.q(q[k]), norm.a(a[k])]), len(DECAYS))
            state = decay * state + (1.0 - decay) * x
            assert hist.features is not h  # an input step invalidates the summary
        else:
            assert hist.features is h
    hist.reset()
    np.testing.assert_array_equal(hist.features, np.zeros(len(decay) + 1))


def test_sari_act_with_its_latent_cache_equals_recomputing_every_step() -> None:
    data = dataset(1)
    model = SariAssistant(SariConfig(steps=60, disc_steps=40, warm_steps=20))
    model.fit(data)
    fresh = copy.deepcopy(model)
    for run in data:
        model.reset()
        fresh.reset()
        for q, a_h in zip(run.q, run.a_h, strict=True):
            fresh._latent = None  # recompute the encoder every step, as before the cache
            a_r, beta = model.act(q, a_h)
            a_ref, beta_ref = fresh.act(q, a_h)
            np.testing.assert_array_equal(a_r, a_ref)
            assert beta == beta_ref
        np.testing.assert_array_equal(model.latent(), fresh.latent())
