"""Shared-control rollouts: the states the robot drags the arm into (``SariConfig.rollouts``)."""

from __future__ import annotations

import numpy as np
import pytest
from support.assist_data import dataset

from assist.deform import DeformConfig
from assist.errors import AssistError
from assist.networks import NumpyMLP
from assist.sari import SariAssistant, SariConfig
from assist.sari.rollouts import shared_rollout, shared_rollouts

DT = 0.02


@pytest.fixture(scope="module")
def model() -> SariAssistant:
    m = SariAssistant(SariConfig(steps=150, disc_steps=60, warm_steps=20))
    m.fit(dataset(per_goal=2, seed=6))
    return m


def _consistent_path(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    a = rng.normal(0.0, 0.3, size=(60, 7))
    a[20:25] = 0.0  # the person lets go for a moment
    q = np.vstack([np.zeros(7), np.cumsum(DT * a, axis=0)[:-1]]) + 0.1
    return q, a


def test_without_the_robot_the_person_follows_the_target_path_exactly(
    model: SariAssistant,
) -> None:
    q_t, a_t = _consistent_path(np.random.default_rng(0))
    enc, dec = NumpyMLP(model.encoder.mlp), NumpyMLP(model.decoder)
    assert model.norm is not None
    q, a = shared_rollout((q_t, a_t), enc, dec, model.norm, 4, 0.0, 2.0, DT)
    np.testing.assert_allclose(q, q_t, atol=1e-12)
    np.testing.assert_allclose(a, a_t, atol=1e-12)


def test_with_full_robot_control_the_arm_moves_by_the_decoder_and_the_person_pulls_back(
    model: SariAssistant,
) -> None:
    q_t, a_t = _consistent_path(np.random.default_rng(1))
    enc, dec = NumpyMLP(model.encoder.mlp), NumpyMLP(model.decoder)
    norm = model.norm
    assert norm is not None
    q, a = shared_rollout((q_t, a_t), enc, dec, norm, 4, 1.0, 2.0, DT)
    model.reset()
    for k in range(len(q) - 1):
        a_r, _ = model.act(q[k], a[k])
        np.testing.assert_allclose(q[k + 1], q[k] + DT * a_r, atol=1e-9)
    idle = ~np.any(a_t != 0, axis=1)
    assert np.all(a[idle] == 0.0)
    top = np.linalg.norm(a_t, axis=1).max()
    assert np.all(np.linalg.norm(a, axis=1) <= top + 1e-9)


def test_rollouts_are_reproducible_and_label_unseen_from_the_onset(model: SariAssistant) -> None:
    pairs = [(np.asarray(i.q), np.asarray(i.a_h)) for i in dataset(per_goal=1, seed=7)]
    enc, dec = NumpyMLP(model.encoder.mlp), NumpyMLP(model.decoder)
    assert model.norm is not None
    runs = [
        shared_rollouts(
            pairs,
            3,
            enc,
            dec,
            model.norm,
            4,
            0.6,
            2.0,
            DeformConfig(),
            np.random.default_rng(9),
            DT,
        )
        for _ in range(2)
    ]
    (seen, unseen), (seen2, unseen2) = runs
    assert len(seen) == len(unseen) == 3
    for (qa, aa), (qb, ab) in zip(seen, seen2, strict=True):
        np.testing.assert_array_equal(qa, qb)
        np.testing.assert_array_equal(aa, ab)
    for (q, a, onset), (q2, _, o2) in zip(unseen, unseen2, strict=True):
        assert onset == o2 and 0 <= onset < len(q)
        np.testing.assert_array_equal(q, q2)
        assert a.shape == q.shape


def test_bad_rollout_settings_are_refused_naming_the_field() -> None:
    with pytest.raises(AssistError, match="rollout_beta"):
        SariConfig(rollout_beta=1.5)
    with pytest.raises(AssistError, match="rollouts"):
        SariConfig(rollouts=-1.0)
