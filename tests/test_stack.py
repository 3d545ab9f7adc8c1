"""Stacking steps in place (assist/steps.py, assist/history.py) against the old concatenation."""

from __future__ import annotations

import numpy as np
import pytest
from support.assist_data import dataset
from support.old_steps import old_batch_features, old_stack

from assist.deform import negatives_with_onset
from assist.errors import AssistError
from assist.history import FEATURES, Normalizer, batch_features
from assist.steps import stack


@pytest.fixture(scope="module")
def pairs() -> list:
    pairs = [(np.asarray(i.q), np.asarray(i.a_h)) for i in dataset(per_goal=2, seed=3)]
    # edge cases: all idle, idle at the start, a single step, a single active step
    q0, a0 = pairs[0]
    idle_start = a0.copy()
    idle_start[:9] = 0.0
    one_active = np.zeros_like(a0[:6])
    one_active[4] = a0[4]
    return [
        *pairs,
        (q0, np.zeros_like(a0)),
        (q0, idle_start),
        (q0[:1], a0[:1]),
        (q0[:6], one_active),
    ]


def _norm(pairs: list) -> Normalizer:
    return Normalizer.fit(
        np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs])
    )


def test_batch_features_in_place_are_the_old_summaries_bit_for_bit(pairs: list) -> None:
    norm = _norm(pairs)
    for q, a_h in pairs:
        want = old_batch_features(norm, q, a_h)
        assert np.array_equal(batch_features(norm, q, a_h), want)
        out = np.full((len(q), FEATURES), np.nan)
        assert batch_features(norm, q, a_h, out=out) is out
        assert np.array_equal(out, want)


def test_batch_features_refuses_a_wrong_output_array(pairs: list) -> None:
    q, a_h = pairs[0]
    with pytest.raises(AssistError, match="out must be float64 of shape"):
        batch_features(_norm(pairs), q, a_h, out=np.empty((len(q), FEATURES), dtype=np.float32))
    with pytest.raises(AssistError, match="out must be float64 of shape"):
        batch_features(_norm(pairs), q, a_h, out=np.empty((len(q) + 1, FEATURES)))


@pytest.mark.parametrize("with_onsets", [False, True])
def test_stack_is_the_old_stack_bit_for_bit(pairs: list, with_onsets: bool) -> None:
    norm = _norm(pairs)
    data = pairs
    onsets = None
    if with_onsets:
        made = negatives_with_onset(pairs[:6], 12, np.random.default_rng(1))
        data = [(q, a) for q, a, _ in made]
        onsets = [o for _, _, o in made]
        assert any(o > 0 for o in onsets)
    new, old = stack(norm, data, onsets), old_stack(norm, data, onsets)
    for field in ("features", "q", "a", "active", "start"):
        got, want = getattr(new, field), getattr(old, field)
        assert got.dtype == want.dtype, field
        assert np.array_equal(got, want), field
