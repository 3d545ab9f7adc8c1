"""The learned assistant's switches from the authors' recipe, each against a hand computation.

``ArbitrationConfig.start_delay`` (a human-only start in seconds),
``SariConfig.disc_input = "positions"`` (start + current hand position) and
``SariConfig.neg_home`` (negatives keep the shared start), and that with all of
them at their defaults nothing a recorded run holds changes.
"""

from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path

import numpy as np
import pytest
from support.assist_data import dataset

from assist.arbitration import Arbiter, ArbitrationConfig
from assist.authors.geometry import hand_position
from assist.deform import negatives_with_onset
from assist.errors import AssistError
from assist.history import Normalizer
from assist.sari import SariAssistant, SariConfig
from assist.sari.samples import discriminator_samples
from study.protocol import load_protocol, protocol_sha256

ROOT = Path(__file__).resolve().parents[1]
TINY = {"steps": 60, "disc_steps": 40, "warm_steps": 10, "recipe": {"trainer": "lean"}}


def test_beta_is_zero_before_the_start_delay_with_or_without_input() -> None:
    cfg = ArbitrationConfig(start_delay=2.0, warmup=0, agreement_window=0)
    arbiter = Arbiter(cfg, dt=0.02)
    betas = [arbiter.step(1.0, active=k % 3 != 0) for k in range(150)]
    # step k (from 0) is at k * 0.02 s: steps 0..99 are before 2 s
    assert betas[:100] == [0.0] * 100
    assert betas[100:] == [pytest.approx(min(0.9, 1.3 * (1.0 - 0.3)))] * 50
    arbiter.reset()  # a new interaction starts the delay again
    assert arbiter.step(1.0, active=True) == 0.0


def test_a_fitted_model_takes_no_control_in_its_first_two_seconds() -> None:
    data = dataset(per_goal=2, seed=5)
    arbitration = ArbitrationConfig(start_delay=2.0, warmup=0, agreement_window=0, offset=0.0)
    model = SariAssistant(SariConfig(**TINY, arbitration=arbitration))
    model.fit(data)
    free = model.with_arbitration(dataclasses.replace(arbitration, start_delay=0.0))
    inter = data[0]
    hold = round(2.0 / inter.dt)
    delayed, undelayed = [], []
    for which, out in ((model, delayed), (free, undelayed)):
        which.reset()
        out.extend(which.act(q, a)[1] for q, a in zip(inter.q, inter.a_h, strict=True))
    assert len(delayed) > hold and max(undelayed[:hold]) > 0.0
    assert delayed[:hold] == [0.0] * hold
    assert delayed[hold:] == undelayed[hold:]  # after the delay, the same rule
    with tempfile.TemporaryDirectory() as d:  # the period travels with the checkpoint
        model.save(Path(d) / "m.pt")
        again = SariAssistant.load(Path(d) / "m.pt")
    again.reset()
    assert [again.act(q, a)[1] for q, a in zip(inter.q, inter.a_h, strict=True)] == delayed


def test_the_positions_input_is_the_hand_at_the_start_and_now() -> None:
    data = dataset(per_goal=2, seed=5)
    model = SariAssistant(SariConfig(**TINY, disc_input="positions"))
    model.fit(data)
    norm = model.norm
    assert norm is not None
    origin = hand_position(norm.q_mean)
    inter = data[2]
    model.reset()
    seen = []
    for k, (q, a) in enumerate(zip(inter.q, inter.a_h, strict=True)):
        x = model.discriminator_input(q, a)
        want = np.concatenate([hand_position(inter.q[0]) - origin, hand_position(q) - origin])
        np.testing.assert_allclose(x, want / 0.05, atol=1e-12)
        if np.any(a != 0.0):
            seen.append(x)
            logit = model.discriminator_logit(x)
        model.act(q, a)
        if np.any(a != 0.0):
            assert model.confidence == pytest.approx(1.0 / (1.0 + np.exp(-logit)), abs=1e-12)
        if k > 40:
            break
    # the training rows are the same numbers (from the normalized table, to rounding)
    rows = model.training_inputs([inter])
    np.testing.assert_allclose(rows[: len(seen)], np.array(seen), atol=1e-5)
    assert set(model.input_groups()) == {"start", "current"}


def test_the_positions_input_refuses_departures() -> None:
    with pytest.raises(AssistError, match="departures"):
        SariConfig(disc_input="positions", departures=1.0)
    with pytest.raises(AssistError, match="disc_input"):
        SariConfig(disc_input="pose")


@pytest.mark.parametrize("home", [False, True])
def test_the_home_steps_are_among_the_negatives_only_with_neg_home(home: bool) -> None:
    data = dataset(per_goal=2, seed=5)
    pairs = [(np.asarray(i.q), np.asarray(i.a_h)) for i in data]
    norm = Normalizer.fit(
        np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs])
    )
    cfg = SariConfig(neg_home=home)
    pos, neg = discriminator_samples(
        pairs, norm, cfg, np.random.default_rng(3), 0.02, augment=False
    )
    made = negatives_with_onset(pairs, 3 * len(pairs), np.random.default_rng(3), cfg.deform, 0.02)
    active = [np.any(a != 0.0, axis=1) for _, a, _ in made]
    before = [int(act[:onset].sum()) for act, (_, _, onset) in zip(active, made, strict=True)]
    assert sum(before) > 0  # some negatives do start as their recording
    after = sum(int(act.sum()) for act in active) - sum(before)
    assert int(neg.active.sum()) == after + (sum(before) if home else 0)
    # the home rows: a negative's first active step before its onset is a positive's step too
    i = next(k for k, b in enumerate(before) if b > 0)
    first = int(np.argmax(active[i]))
    row = sum(len(q) for q, _, _ in made[:i]) + first
    assert bool(neg.active[row]) is home
    hit = np.all(np.isclose(pos.q, neg.q[row]), axis=1) & np.all(
        np.isclose(pos.a, neg.a[row]), axis=1
    )
    assert hit.any()


GOLDEN = Path(__file__).parent / "data" / "return_defaults_golden.npz"


def _default_rollout() -> tuple[np.ndarray, np.ndarray, SariAssistant]:
    """A small default fit replayed on two of its interactions, on one torch thread."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        data = dataset(per_goal=2, seed=5)
        model = SariAssistant(SariConfig(**TINY))
        model.fit(data)
        actions, betas = [], []
        for inter in data[:2]:
            model.reset()
            for q, a in zip(inter.q, inter.a_h, strict=True):
                a_r, beta = model.act(q, a)
                actions.append(np.asarray(a_r, dtype=np.float64))
                betas.append(float(beta))
    finally:
        torch.set_num_threads(threads)
    return np.array(actions), np.array(betas), model


def test_the_new_options_at_their_defaults_leave_recordings_as_they_were() -> None:
    """Digests computed on the commit before the options existed (50c95d7), same environment."""
    cfg = SariConfig()
    assert (cfg.disc_input, cfg.neg_home, cfg.arbitration.start_delay) == ("history", False, 0.0)
    out = cfg.to_dict()
    assert "disc_input" not in out and "neg_home" not in out
    assert "start_delay" not in out["arbitration"]
    assert SariConfig.from_dict(out) == cfg
    on = SariConfig(neg_home=True, arbitration=ArbitrationConfig(start_delay=2.0)).to_dict()
    assert on["neg_home"] is True and on["arbitration"]["start_delay"] == 2.0
    a_r, beta, model = _default_rollout()
    golden = np.load(GOLDEN)
    # The golden arrays were written on the commit before the options existed (50c95d7),
    # one torch thread; a tolerance, not a digest, so another CPU's float rounding passes
    # while a changed input, sample or rule (differences of order 0.1) does not.
    np.testing.assert_allclose(a_r, golden["a_r"], rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(beta, golden["beta"], rtol=1e-4, atol=1e-5)
    assert "dt" not in model.metadata()
    paper = protocol_sha256(load_protocol(ROOT / "protocols" / "paper.yaml"))
    assert paper == "85a4a39bb35270ceb1985c4d7adf8d624f8e7b7aeccd2674c77d9c7e83e1b1db"
