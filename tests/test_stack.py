"""Stacking steps in place (assist/steps.py, assist/history.py) against golden arrays.

tests/data/stack_golden.npz holds the inputs (interactions, their scaling,
negatives with their onsets) and what the old code, one summary array per
interaction concatenated afterwards, returned for them: stacking in place must
give the same arrays bit for bit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from support import numerics

from assist.errors import AssistError
from assist.history import FEATURES, Normalizer, batch_features
from assist.steps import stack

GOLDEN = Path(__file__).parent / "data" / "stack_golden.npz"


@pytest.fixture(scope="module")
def golden() -> dict[str, np.ndarray]:
    numerics.require_pinned()
    with np.load(GOLDEN) as data:
        return dict(data)


def _split(golden: dict[str, np.ndarray], prefix: str = "") -> list:
    """The interactions ``(q, a_h)`` stored end to end, cut at their lengths."""
    cuts = np.cumsum(golden[f"{prefix}lengths"])[:-1]
    return list(
        zip(
            np.split(golden[f"{prefix}q"], cuts),
            np.split(golden[f"{prefix}a_h"], cuts),
            strict=True,
        )
    )


def _norm(golden: dict[str, np.ndarray]) -> Normalizer:
    return Normalizer(golden["q_mean"], golden["q_scale"], golden["a_scale"])


@pytest.fixture(scope="module")
def pairs(golden: dict[str, np.ndarray]) -> list:
    return _split(golden)


def test_the_golden_inputs_hold_the_edge_cases(golden: dict[str, np.ndarray], pairs: list) -> None:
    lengths = [len(q) for q, _ in pairs]
    assert 1 in lengths and 6 in lengths  # a single step; a single active step
    assert any(not a.any() for _, a in pairs)  # all idle
    assert (golden["neg_onsets"] > 0).any()


def test_batch_features_in_place_are_the_old_summaries_bit_for_bit(
    golden: dict[str, np.ndarray], pairs: list
) -> None:
    norm = _norm(golden)
    wants = np.split(golden["stack_plain_features"], np.cumsum(golden["lengths"])[:-1])
    for (q, a_h), want in zip(pairs, wants, strict=True):
        assert np.array_equal(batch_features(norm, q, a_h), want)
        out = np.full((len(q), FEATURES), np.nan)
        assert batch_features(norm, q, a_h, out=out) is out
        assert np.array_equal(out, want)


def test_batch_features_refuses_a_wrong_output_array(
    golden: dict[str, np.ndarray], pairs: list
) -> None:
    q, a_h = pairs[0]
    norm = _norm(golden)
    with pytest.raises(AssistError, match="out must be float64 of shape"):
        batch_features(norm, q, a_h, out=np.empty((len(q), FEATURES), dtype=np.float32))
    with pytest.raises(AssistError, match="out must be float64 of shape"):
        batch_features(norm, q, a_h, out=np.empty((len(q) + 1, FEATURES)))


@pytest.mark.parametrize("with_onsets", [False, True])
def test_stack_is_the_old_stack_bit_for_bit(
    golden: dict[str, np.ndarray], pairs: list, with_onsets: bool
) -> None:
    data, onsets, tag = pairs, None, "plain"
    if with_onsets:
        data, onsets, tag = _split(golden, "neg_"), golden["neg_onsets"].tolist(), "onsets"
    new = stack(_norm(golden), data, onsets)
    for field in ("features", "q", "a", "active", "start"):
        got, want = getattr(new, field), golden[f"stack_{tag}_{field}"]
        assert got.dtype == want.dtype, field
        assert np.array_equal(got, want), field
