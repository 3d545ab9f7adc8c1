"""Departure negatives: human actions that push away from the decoder's proposal."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
from support.assist_data import dataset

from assist.errors import AssistError
from assist.history import Normalizer
from assist.sari import SariAssistant, SariConfig
from assist.sari.departures import at_cosine, departure_actions
from assist.steps import stack

QUICK = SariConfig(steps=200, disc_steps=150, warm_steps=50)


def _cos(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))


@pytest.mark.parametrize("bound", [-0.5, 0.0, 0.3, 0.9])
def test_directions_at_cosine_stay_at_or_below_the_bound_and_are_unit(bound: float) -> None:
    rng = np.random.default_rng(0)
    proposal = rng.normal(size=(500, 7)) * rng.uniform(0.1, 5.0, size=(500, 1))
    d = at_cosine(proposal, bound, rng)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-9)
    c = _cos(d, proposal)
    assert c.max() <= bound + 1e-9
    assert c.min() >= -1.0 - 1e-9
    # spread over the whole allowed range, not piled at one cosine
    assert c.min() < -1.0 + 0.2 * (bound + 1.0)
    assert c.max() > bound - 0.2 * (bound + 1.0)


@pytest.mark.parametrize("mode", ["other", "random"])
def test_departure_actions_never_agree_with_the_proposal_beyond_the_bound(mode: str) -> None:
    pairs = [(np.asarray(i.q), np.asarray(i.a_h)) for i in dataset(per_goal=2, seed=1)]
    q_all = np.concatenate([p[0] for p in pairs])
    a_all = np.concatenate([p[1] for p in pairs])
    data = stack(Normalizer.fit(q_all, a_all), pairs)
    rng = np.random.default_rng(2)
    rows = np.flatnonzero(data.active)[:300]
    proposal = data.a[rows] + rng.normal(0.0, 0.3, size=(len(rows), 7))  # near the person's
    a = departure_actions(data, rows, proposal, 0.3, mode, rng)
    assert a.shape == (len(rows), 7)
    assert np.all(_cos(a, proposal) <= 0.3 + 1e-9)
    assert np.all(np.linalg.norm(a, axis=1) > 0)
    if mode == "other":  # mostly actions a person really took elsewhere
        recorded = {tuple(np.round(r, 12)) for r in data.a[data.active]}
        taken = np.mean([tuple(np.round(r, 12)) in recorded for r in a])
        assert taken > 0.5


def test_bad_departure_settings_are_refused_naming_the_field() -> None:
    with pytest.raises(AssistError, match="departure_mode"):
        SariConfig(departure_mode="sideways")
    with pytest.raises(AssistError, match="departure_bound"):
        SariConfig(departure_bound=-1.0)
    with pytest.raises(AssistError, match="departures"):
        SariConfig(departures=-0.5)


def test_a_fit_with_departures_is_deterministic_for_a_seed() -> None:
    data = dataset(per_goal=2, seed=3)
    cfg = SariConfig(steps=100, disc_steps=60, warm_steps=20, departures=1.0)
    a, b = SariAssistant(cfg), SariAssistant(cfg)
    for m in (a, b):
        m.fit(data)
    for (name, pa), (_, pb) in zip(
        a.discriminator.state_dict().items(), b.discriminator.state_dict().items(), strict=True
    ):
        assert torch.equal(pa, pb), name


def test_departures_lower_the_confidence_when_the_person_pushes_against_the_robot() -> None:
    data = dataset(per_goal=3, seed=4)
    plain = SariAssistant(QUICK)
    with_dep = SariAssistant(dataclasses.replace(QUICK, departures=1.0))
    scores = []
    for model in (plain, with_dep):
        model.fit(data)
        inter = data[0]
        model.reset()
        conf = []
        for k, (q, a_h) in enumerate(zip(inter.q, inter.a_h, strict=True)):
            a_r, _ = model.act(q, a_h)
            if k > 20 and np.any(a_h != 0):
                # the same history and state, the person pushing straight against the robot
                _, fast_dec, disc = model._fast  # type: ignore[misc]
                norm, hist = model.norm, model._history
                assert norm is not None and hist is not None
                an = -norm.a(a_r) * np.linalg.norm(norm.a(a_h)) / np.linalg.norm(norm.a(a_r))
                x = np.concatenate([hist.features, norm.q(q), an, an - norm.a(a_r)])
                conf.append(1.0 / (1.0 + np.exp(-float(disc(x)[0]))))
        scores.append(float(np.mean(conf)))
    assert scores[1] < scores[0]
    assert scores[1] < 0.5
