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


def test_the_default_keeps_the_agreement_gate_and_leaves_the_new_options_off() -> None:
    # The default decision of the return tuning (log: study/experiments/tuned/return_new_log.md):
    # with the gate off, no learned option returned control on round 1 of a new task on
    # every tuning seed (the windowed confidence: 1.07 x No Assist and 100 % on seed 20,
    # a participant at 1.45 x and 50 % on seed 21), so the gate stays in the default and
    # the new options are named settings, off.
    cfg = SariConfig()
    assert cfg.arbitration.agreement_window == 25
    assert (cfg.confidence_window, cfg.departures, cfg.rollouts) == (0, 0.0, 0.0)
