"""The learned assistant and the imitation baselines, on synthetic joint-space reaches."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from support.assist_data import GOALS, HOME, dataset, reach

from assist.dagger import DAgger, DaggerConfig
from assist.dropout import DropoutDAgger
from assist.errors import AssistError
from assist.networks import MLP, NumpyMLP
from assist.sari import SariAssistant, SariConfig

QUICK = SariConfig(steps=600, disc_steps=400, warm_steps=100)
QUICK_DAGGER = DaggerConfig(steps=500)


@pytest.fixture(scope="module")
def data() -> list:
    return dataset(per_goal=5, seed=0)


@pytest.fixture(scope="module")
def sari(data: list) -> SariAssistant:
    model = SariAssistant(QUICK)
    model.report = model.fit(data)  # type: ignore[attr-defined]
    return model


def _rollout(model, interaction, steps: int | None = None):  # type: ignore[no-untyped-def]
    model.reset()
    out = [
        model.act(q, a) for q, a in zip(interaction.q[:steps], interaction.a_h[:steps], strict=True)
    ]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out])


def test_numpy_twin_equals_the_torch_network() -> None:
    torch.manual_seed(0)
    mlp = MLP([5, 16, 16, 3])
    x = np.random.default_rng(0).normal(size=(10, 5))
    expected = mlp(torch.as_tensor(x, dtype=torch.float32)).detach().numpy()
    np.testing.assert_allclose(NumpyMLP(mlp)(x), expected, atol=1e-5)


def test_an_untrained_assistant_never_takes_control() -> None:
    model = SariAssistant(QUICK)
    model.reset()
    a_r, beta = model.act(HOME, np.ones(7))
    assert beta == 0.0 and np.all(a_r == 0.0)


def test_idle_steps_leave_the_recognized_latent_unchanged(sari: SariAssistant) -> None:
    inter = reach("left", np.random.default_rng(5), idle_every=10_000)
    sari.reset()
    for q, a in zip(inter.q[:40], inter.a_h[:40], strict=True):
        sari.act(q, a)
    z = sari.latent()
    beta = sari.arbiter.beta
    q = inter.q[40]
    for _ in range(30):  # the robot moves on its own, the human is idle
        _, b = sari.act(q, np.zeros(7))
        q = q + 0.02 * np.ones(7) * 0.1
    np.testing.assert_array_equal(sari.latent(), z)
    assert b == pytest.approx(beta)


def test_the_latent_tells_the_goals_apart(sari: SariAssistant) -> None:
    rng = np.random.default_rng(11)
    codes = {}
    for goal in GOALS:
        inter = reach(goal, rng, idle_every=10_000)
        sari.reset()
        for q, a in zip(inter.q[:25], inter.a_h[:25], strict=True):  # half a second of input
            sari.act(q, a)
        codes[goal] = sari.latent()
    # each goal's code is nearer the same goal's code from another reach than to other goals'
    rng2 = np.random.default_rng(12)
    for goal in GOALS:
        inter = reach(goal, rng2, idle_every=10_000)
        sari.reset()
        for q, a in zip(inter.q[:25], inter.a_h[:25], strict=True):
            sari.act(q, a)
        z = sari.latent()
        nearest = min(codes, key=lambda g: np.linalg.norm(codes[g] - z))
        assert nearest == goal


def test_the_robot_replicates_the_person_once_it_knows_the_goal(sari: SariAssistant) -> None:
    # lead for half a second, then let the decoder drive alone in joint space
    for goal, target in GOALS.items():
        inter = reach(goal, np.random.default_rng(21), idle_every=10_000)
        sari.reset()
        q = inter.q[0]
        for k in range(25):
            sari.act(inter.q[k], inter.a_h[k])
            q = inter.q[k + 1]
        for _ in range(300):
            a_r, _ = sari.act(q, np.zeros(7))
            q = q + 0.02 * a_r
        assert np.linalg.norm(q - target) < 0.15, goal


def test_the_discriminator_separates_held_out_real_from_deformed() -> None:
    # Recorded interactions of a simulated participant in the physics scene, 5 of
    # every task, and the default training round (as `sari bench train`).
    from assist.base import NoAssist
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.people.simulated import SimulatedParticipant
    from study.trial.loop import run_trial
    from study.trial.tasks import TASKS, get_task

    rng = np.random.default_rng(0)
    with Scene() as scene:
        data = [
            run_trial(
                scene, get_task(t), SimulatedParticipant(), NoAssist(), SafetyFilter(), rng=rng
            ).interaction()
            for t in TASKS
            for _ in range(5)
        ]
    report = SariAssistant().fit(data)
    assert report.metrics["auc"] >= 0.9


def test_beta_is_high_on_seen_behaviour_and_low_on_new_behaviour(sari: SariAssistant) -> None:
    seen = reach("far", np.random.default_rng(31), idle_every=10_000)
    _, beta_seen = _rollout(sari, seen)
    # a new task: a reach towards a goal nobody demonstrated
    new_goal = HOME + np.array([0.0, -0.5, 0.8, -0.3, 0.5, 0.4, -0.6])
    rng = np.random.default_rng(32)
    q, qs, acts = HOME.copy(), [], []
    for _ in range(150):  # the same person and joystick: same speed profile as the reaches
        err = new_goal - q
        a = err * min(1.0, 0.5 / np.linalg.norm(err)) * 2.0 + rng.normal(0, 0.03, 7)
        qs.append(q.copy())
        acts.append(a)
        q = q + 0.02 * a
    model_q, model_a = np.array(qs), np.array(acts)
    sari.reset()
    beta_new = np.array([sari.act(qq, aa)[1] for qq, aa in zip(model_q, model_a, strict=True)])
    assert beta_seen[20:].mean() > 0.6
    assert beta_new[20:].mean() < 0.3


def test_same_seed_same_fit_and_different_seed_differs(data: list) -> None:
    a = SariAssistant(QUICK)
    b = SariAssistant(QUICK)
    c = SariAssistant(SariConfig(steps=600, disc_steps=400, warm_steps=100, seed=1))
    small = data[::3]
    for m in (a, b, c):
        m.fit(small)
    for (na, pa), (_, pb) in zip(
        a.decoder.state_dict().items(), b.decoder.state_dict().items(), strict=True
    ):
        assert torch.equal(pa, pb), na
    assert not torch.equal(a.decoder.net[0].weight, c.decoder.net[0].weight)
    ra, _ = _rollout(a, small[0], 50)
    rb, _ = _rollout(b, small[0], 50)
    np.testing.assert_array_equal(ra, rb)


def test_save_and_load_give_identical_actions(
    sari: SariAssistant, tmp_path: Path, data: list
) -> None:
    path = sari.save(tmp_path / "round1.pt")
    meta = json.loads(path.with_suffix(".json").read_text())
    assert meta["kind"] == "sari" and meta["trained_on"] == len(data)
    loaded = SariAssistant.load(path)
    a1, b1 = _rollout(sari, data[0], 80)
    a2, b2 = _rollout(loaded, data[0], 80)
    np.testing.assert_array_equal(a1, a2)
    np.testing.assert_array_equal(b1, b2)


def test_a_corrupt_or_mismatched_checkpoint_is_a_clear_error(
    sari: SariAssistant, tmp_path: Path
) -> None:
    path = sari.save(tmp_path / "m.pt")
    path.write_bytes(b"not a checkpoint")
    with pytest.raises(AssistError, match="cannot read checkpoint weights"):
        SariAssistant.load(path)
    path = sari.save(tmp_path / "m2.pt")
    meta = json.loads(path.with_suffix(".json").read_text())
    meta["config"]["latent"] = 6  # the weights were trained with 4
    path.with_suffix(".json").write_text(json.dumps(meta))
    with pytest.raises(AssistError, match="do not match"):
        SariAssistant.load(path)
    meta["kind"] = "dagger"
    path.with_suffix(".json").write_text(json.dumps(meta))
    with pytest.raises(AssistError, match="expected 'sari'"):
        SariAssistant.load(path)
    with pytest.raises(AssistError, match="cannot read checkpoint metadata"):
        SariAssistant.load(tmp_path / "missing.pt")


def test_warm_start_keeps_the_weights_and_trains_on(sari: SariAssistant, data: list) -> None:
    model = SariAssistant(QUICK)
    model.fit(data[:6])
    before = model.decoder.net[0].weight.detach().clone()
    report = model.fit(data, warm_start=True)
    after = model.decoder.net[0].weight.detach()
    assert not torch.equal(before, after)
    assert torch.allclose(before, after, atol=0.5)  # continued, not re-initialized
    assert report.interactions == len(data)
    with pytest.raises(AssistError, match="no interactions"):
        model.fit([])


def test_dagger_clones_and_round_trips(data: list, tmp_path: Path) -> None:
    model = DAgger(QUICK_DAGGER)
    report = model.fit(data)
    assert report.losses[-1] < report.losses[0]
    a1, b1 = _rollout(model, data[1], 60)
    assert np.all(b1[: model.config.warmup] == 0.0) and np.all(
        b1[model.config.warmup + 1 :] == model.config.beta
    )
    loaded = DAgger.load(model.save(tmp_path / "d.pt"))
    a2, _ = _rollout(loaded, data[1], 60)
    np.testing.assert_array_equal(a1, a2)


def test_dropout_is_the_learned_encoder_decoder_and_trusts_itself_on_its_own_data(
    data: list, tmp_path: Path
) -> None:
    model = DropoutDAgger(QUICK)
    model.fit(data)
    assert model.config.dropout > 0 and model.decoder.dropout == model.config.dropout
    assert model.spread_quantiles is not None
    assert np.all(np.diff(model.spread_quantiles) >= 0)
    # the confidence is the share of training steps with at least this spread
    lo, hi = model.spread_quantiles[0], model.spread_quantiles[-1]
    assert model.confidence_of(lo - 1.0) == 1.0 and model.confidence_of(hi + 1.0) == 0.0
    _, beta_train = _rollout(model, data[2])
    warm = model.config.arbitration.warmup
    assert (beta_train[warm:] > 0).mean() > 0.6
    # far from anything it saw, the samples disagree more than on nearly all training steps
    model.reset()
    far = HOME + 1.5
    for _ in range(30):
        model.act(far, np.full(7, 0.3))
    assert model.confidence < 0.1
    # its MC samples are reproducible trial to trial and across a checkpoint
    _, again = _rollout(model, data[2])
    np.testing.assert_array_equal(beta_train, again)
    loaded = DropoutDAgger.load(model.save(tmp_path / "drop.pt"))
    _, reloaded = _rollout(loaded, data[2])
    np.testing.assert_array_equal(beta_train, reloaded)


def test_dagger_and_the_learned_assistant_share_one_recipe() -> None:
    from dataclasses import replace

    sari, dagger = SariConfig(), DaggerConfig()
    # the same recipe but for the latent's terms, and the same steps per round
    assert dagger.recipe == replace(sari.recipe, kl_weight=0.0, earlier_prefix=0.0)
    assert dagger.steps == sari.steps
    with pytest.raises(AssistError, match="act on a latent"):
        DaggerConfig(recipe=sari.recipe)
    # DAgger sees the state only (its width is its own, tuned hyperparameter)
    assert DAgger(dagger).policy.sizes == (7, dagger.hidden, dagger.hidden, 7)
    assert DAgger(DaggerConfig(history=True)).policy.sizes[0] > 7


def test_training_anneals_the_learning_rate_to_its_final_share() -> None:
    import torch

    from assist.recipe import annealed

    weight = torch.nn.Parameter(torch.zeros(3))
    opt = torch.optim.Adam([weight], lr=3e-3)
    sched = annealed(opt, 200, 0.05)
    rates = []
    for _ in range(200):
        opt.step()
        sched.step()
        rates.append(opt.param_groups[0]["lr"])
    assert all(b <= a + 1e-15 for a, b in zip(rates, rates[1:], strict=False))
    assert rates[-1] == pytest.approx(3e-3 * 0.05, rel=1e-9)
    flat = torch.optim.Adam([weight], lr=1e-3)
    constant = annealed(flat, 50, 1.0)
    flat.step()
    constant.step()
    assert constant.get_last_lr() == [1e-3]
