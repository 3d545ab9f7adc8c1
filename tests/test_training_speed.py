"""Warm-started refits and training profiles: determinism, resume identity, held-out quality."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from support.assist_data import dataset
from threadpoolctl import threadpool_limits

from assist.sari import SariAssistant, SariConfig
from study.bench.fit_quality import held_out_quality
from study.errors import UsageError
from study.protocol.assistants import BUILTIN, learner_config
from study.run.learners import TRAINING_PROFILES, Model, with_profile

TINY = {"sari": {"steps": 60, "disc_steps": 30, "warm_steps": 20}}
WARM = {**TINY, "profile": "fast"}


@pytest.fixture(scope="module")
def data() -> list:
    return dataset(per_goal=3, seed=0)


def _weights(model: SariAssistant) -> list[torch.Tensor]:
    nets = (model.encoder, model.decoder, model.discriminator)
    return [p.detach().clone() for net in nets for p in net.parameters()]


def _same(a: SariAssistant, b: SariAssistant) -> bool:
    return all(torch.equal(x, y) for x, y in zip(_weights(a), _weights(b), strict=True))


def _model_over_rounds(data: list, sizes: list[int], fit_each: bool, train: dict) -> Model:
    """A phase's model through rounds on the first ``sizes`` interactions (seeds 10, 11, ...)."""
    model = Model(SariAssistant())
    for k, n in enumerate(sizes):
        model.next_round(k, data[:n], 10 + k)
        if fit_each or k == len(sizes) - 1:
            model.fit(BUILTIN["sari"], train)
    return model


def test_a_profile_puts_its_overrides_under_the_explicit_ones() -> None:
    resolved = with_profile({"profile": "fast", "sari": {"steps": 7}})
    assert resolved["sari"]["steps"] == 7
    assert resolved["sari"]["warm_start"] is True
    assert resolved["dagger"]["steps"] == TRAINING_PROFILES["fast"]["sari"]["steps"]
    assert with_profile({}) == {}  # a run recorded without a profile trains as the paper


def test_an_unknown_profile_is_refused_with_the_known_ones() -> None:
    with pytest.raises(UsageError, match="unknown training profile 'quick'.*fast, paper"):
        with_profile({"profile": "quick"})


def test_a_warm_refit_starts_from_the_previous_round(data: list) -> None:
    warm = _model_over_rounds(data, [6, 9], fit_each=True, train=WARM)
    first = _model_over_rounds(data, [6], fit_each=True, train=WARM)
    cold = _model_over_rounds(data, [6, 9], fit_each=True, train=TINY)
    # it kept the first round's normalizer: it continued rather than restarted
    assert np.array_equal(warm.assistant.norm.q_mean, first.assistant.norm.q_mean)
    assert not np.array_equal(cold.assistant.norm.q_mean, first.assistant.norm.q_mean)
    assert warm.assistant.trained_on == 9 and warm.held == 1


def test_the_same_seeds_give_the_same_warm_started_weights(data: list) -> None:
    a = _model_over_rounds(data, [6, 9, 12], fit_each=True, train=WARM)
    b = _model_over_rounds(data, [6, 9, 12], fit_each=True, train=WARM)
    assert _same(a.assistant, b.assistant)


def test_a_resumed_model_refits_the_chain_to_the_same_weights(data: list) -> None:
    # uninterrupted: every round fit in turn; resumed: the earlier rounds were
    # committed before the kill, so only the last is asked for, and its chain is refit
    uninterrupted = _model_over_rounds(data, [6, 9, 12], fit_each=True, train=WARM)
    resumed = _model_over_rounds(data, [6, 9, 12], fit_each=False, train=WARM)
    assert _same(uninterrupted.assistant, resumed.assistant)


def test_a_fast_fit_predicts_held_out_reaches_nearly_as_well_as_the_paper_fit(data: list) -> None:
    """Behaviour, not time: the cheaper setting must stay close on interactions it never saw."""
    train = [x for i, x in enumerate(data) if i % 3 != 2]
    hold = data[2::3]  # one reach to every goal
    errors = {}
    for name, steps in (("paper", {}), ("fast", dict(TRAINING_PROFILES["fast"]["sari"]))):
        steps.pop("warm_start", None)
        model = SariAssistant(learner_config("sari", steps, {"seed": 3}))
        with threadpool_limits(limits=1):  # as a session runs: one BLAS thread
            model.fit(train)
            errors[name] = held_out_quality(model, hold, seed=0)
    assert errors["fast"]["action_error"] <= errors["paper"]["action_error"] + 0.05
    assert errors["fast"]["auc"] >= errors["paper"]["auc"] - 0.05


def test_the_paper_profile_keeps_autograd_and_fast_takes_the_lean_step(data: list) -> None:
    paper, fast = with_profile({"profile": "paper"}), with_profile({"profile": "fast"})
    assert SariConfig().recipe.trainer == "autograd" and "trainer" not in paper.get("sari", {})
    # the shared recipe: DAgger and Dropout (the sari layer) get the same trainer
    assert fast["sari"]["trainer"] == fast["dagger"]["trainer"] == "lean"
    model = _model_over_rounds(data, [6], fit_each=True, train=WARM)
    assert model.assistant.metadata()["config"]["trainer"] == "lean"  # recorded with the weights
