"""The confidence judged over the interaction so far (``SariConfig.confidence_window``)."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest
from support.assist_data import dataset

from assist.errors import AssistError
from assist.sari import SariAssistant, SariConfig


def _confidences(model: SariAssistant, q: np.ndarray, a_h: np.ndarray) -> np.ndarray:
    model.reset()
    out = []
    for qq, aa in zip(q, a_h, strict=True):
        model.act(qq, aa)
        if np.any(aa != 0):
            out.append(model.confidence)
    return np.array(out)


def test_the_windowed_confidence_is_the_exponential_mean_of_the_step_logits() -> None:
    data = dataset(per_goal=2, seed=5)
    model = SariAssistant(SariConfig(steps=200, disc_steps=150, warm_steps=50))
    model.fit(data)
    inter = data[1]
    step = _confidences(model, inter.q, inter.a_h)
    logits = np.log(step / (1.0 - step))
    window = 7
    windowed = copy.copy(model)
    windowed.config = dataclasses.replace(model.config, confidence_window=window)
    got = _confidences(windowed, inter.q, inter.a_h)
    mean, expected = logits[0], []
    for i, x in enumerate(logits):
        mean = x if i == 0 else mean + (x - mean) / window
        expected.append(1.0 / (1.0 + np.exp(-mean)))
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12)
    # a window of 1 is the step's own confidence
    windowed.config = dataclasses.replace(model.config, confidence_window=1)
    np.testing.assert_allclose(_confidences(windowed, inter.q, inter.a_h), step, atol=1e-12)


def test_a_negative_window_is_refused_naming_the_field() -> None:
    with pytest.raises(AssistError, match="confidence_window"):
        SariConfig(confidence_window=-1)


def test_the_default_is_the_papers_rule_with_the_windowed_confidence_and_no_gate() -> None:
    # The default decision of issue 12 (log: study/experiments/tuned/return_new_log.md):
    # on the tuning seed the windowed confidence alone returned control on round 1 of a
    # new task (effort 1.04 x No Assist, success 100 %), so the gate is off by default
    # (an optional setting) and the negatives that did not help stay off.
    cfg = SariConfig()
    assert cfg.arbitration.agreement_window == 0
    assert cfg.confidence_window == 25
    assert (cfg.departures, cfg.rollouts) == (0.0, 0.0)
