"""The authors' rows of the simulations: their simulated human, their Dropout, their claims."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import torch

from assist.authors.assistant import network
from assist.authors.dropout import AuthorsDropout, sampled
from assist.base import Assistant
from assist.networks import MLP, NumpyMLP
from study.experiments.authors_human import HOME_SPREAD, JointLead, home_offsets, lead_command


def test_the_lead_is_a_clipped_joint_p_controller_with_clipped_noise_ramped_in() -> None:
    q = np.zeros(7)
    goal = np.array([0.5, -0.05, 0.0, 0.2, -1.0, 0.01, 0.0])
    noise = np.array([0.2, 0.0, -0.1, 0.05, 0.0, 0.0, -0.2])
    # per joint: clip(goal - q, ±0.1) + clip(noise, ±0.075)
    full = np.array([0.175, -0.05, -0.075, 0.15, -0.1, 0.01, -0.075])
    assert np.allclose(lead_command(q, goal, noise, 0), 0.2 * full)  # first command: a fifth
    assert np.allclose(lead_command(q, goal, noise, 2), 0.6 * full)
    assert np.allclose(lead_command(q, goal, noise, 4), full)
    assert np.allclose(lead_command(q, goal, noise, 40), full)


def test_the_home_pose_moves_only_the_first_three_joints_within_their_spread() -> None:
    rng = np.random.default_rng(0)
    draws = np.array([home_offsets(rng) for _ in range(2000)])
    assert np.all(draws[:, 3:] == 0.0)
    assert np.all(np.abs(draws[:, :3]) <= np.asarray(HOME_SPREAD))
    # uniform: the largest draws come close to the bounds on each joint
    assert np.all(np.abs(draws[:, :3]).max(axis=0) > 0.98 * np.asarray(HOME_SPREAD))


class _Echo(Assistant):
    name = "echo"

    def __init__(self) -> None:
        self.seen: list[np.ndarray] = []

    def reset(self) -> None:
        self.seen = []

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        self.seen.append(np.array(a_h))
        return np.full(7, 0.3), 0.2


def test_the_person_leads_for_half_a_second_then_the_model_acts_alone() -> None:
    model = _Echo()
    lead = JointLead(model, np.ones(7), np.random.default_rng(1), dt=0.02)
    lead.reset()
    q = np.zeros(7)
    outs = [lead.act(q, np.zeros(7)) for _ in range(30)]
    assert all(beta == 1.0 for _, beta in outs)
    # 25 steps of 0.02 s: the person's command, which the model is given as a_H
    for k in range(25):
        assert np.allclose(outs[k][0], lead_command(q, np.ones(7), lead.noise, k))
        assert np.allclose(model.seen[k], outs[k][0])
    for k in range(25, 30):
        assert np.allclose(outs[k][0], 0.3) and not np.any(model.seen[k])


def test_their_dropout_follows_each_hidden_tanh_and_changes_no_initial_weight() -> None:
    torch.manual_seed(0)
    plain = MLP([14, 7, 1])
    torch.manual_seed(0)
    theirs = network([14, 7, 1], 0.1)
    kinds = [type(m).__name__ for m in theirs.net]
    assert kinds == ["Linear", "Tanh", "Dropout", "Linear"]
    for a, b in zip(plain.parameters(), theirs.parameters(), strict=True):
        assert torch.equal(a, b)
    x = np.random.default_rng(2).normal(size=(1, 3, 14))
    fast = NumpyMLP(theirs)
    # at rate 0 the sampled pass is the deterministic network
    assert np.allclose(sampled(fast, x, 0.0, np.random.default_rng(0)), fast(x))


def test_their_dropouts_confidence_is_the_share_of_training_spreads_at_least_as_large() -> None:
    model = AuthorsDropout()
    model.spread_quantiles = np.linspace(0.0, 1.0, 101)  # spreads uniform on [0, 1]
    assert model.confidence_of(0.25) == pytest.approx(0.75)
    assert model.confidence_of(2.0) == 0.0 and model.confidence_of(-1.0) == 1.0


def _return_seed(k: int) -> dict[str, Any]:
    def row(beta: float, area: float) -> dict[str, Any]:
        return {
            "mean_beta": beta,
            "mean_beta_trial": beta / 2,
            "success": 1.0,
            "auc": area,
            "unseen_trusted": 0.1,
            "seen_trusted": 0.6,
            "beta": [beta],
            "roc": {},
        }

    return {
        "authors": row(0.30 + 0.01 * k, 0.70),
        "authors_dropout": row(0.20 + 0.03 * k, 0.60 + 0.01 * k),
    }


def test_the_return_table_decides_the_authors_claims_on_the_same_seeds() -> None:
    from study.experiments.returning_authors import authors_return_table

    table = authors_return_table([_return_seed(k) for k in range(4)])
    claims = table["claims"]
    # differences 0.10 - 0.02 k: mean 0.07; AUC 0.10 - 0.01 k: mean 0.085
    assert claims["authors_beta_above_dropout"]["estimate"] == pytest.approx(0.07)
    assert claims["authors_auc_above_dropout"]["estimate"] == pytest.approx(0.085)
    # their Ours' beta 0.315 on average: not above a half
    keep = claims["authors_keeps_most_control"]
    assert keep["estimate"] == pytest.approx(0.315) and not keep["holds"]
    assert table["means"]["authors"]["mean_beta_trial"] == pytest.approx(0.1575)
    assert authors_return_table([{"sari": {}, "dropout": {}}]) == {}


def _new_tasks_seed(k: int, authors: bool) -> dict[str, Any]:
    sigmas = ("0.05", "0.3")
    names = {"noassist": 1.0, "sari": 0.6 + 0.01 * k}
    if authors:
        names["authors"] = 0.9 - 0.02 * k

    def part(keys: tuple[str, ...], sig: tuple[str, ...]) -> dict[str, Any]:
        return {key: {n: {s: v for s in sig} for n, v in names.items()} for key in keys}

    effort = {
        "fig8": part(("seen", "new"), ("0.1",)),
        "fig9": part(("seen",), sigmas),
        "extension": part(("new",), sigmas),
    }
    out = {"seed": k, "effort": effort, "success": effort}
    if authors:
        out["authors_effort"] = effort
    return out


def test_the_new_tasks_table_has_the_authors_claims_beside_saris() -> None:
    from study.experiments.new_tasks import new_tasks_table

    table = new_tasks_table([_new_tasks_seed(k, True) for k in range(4)])
    claims = table["claims"]
    # their Ours: 0.9 - 0.02 k against 1.0, a mean difference of -0.13
    ours = claims["authors_fig8_seen_effort_below_noassist"]
    assert ours["estimate"] == pytest.approx(-0.13) and ours["holds"]
    assert claims["fig8_seen_effort_below_noassist"]["estimate"] == pytest.approx(-0.385)
    assert claims["authors_fig9_seen_effort_below_noassist_at_every_sigma"]["holds"]
    ext = table["extension"]["claims"]["authors_new_effort_no_worse_at_every_sigma"]
    assert ext["holds"]  # -0.13 is below the 0.1 margin on every seed
    assert table["authors_effort"]["fig8"]["seen"]["authors"]["0.1"] == pytest.approx(0.87)
    older = new_tasks_table([_new_tasks_seed(k, False) for k in range(3)])
    assert not any(name.startswith("authors") for name in older["claims"])


def test_the_recognition_table_decides_every_row_under_the_authors_human_too() -> None:
    from study.experiments.recognition import recognition_table

    def seed(k: int) -> dict[str, Any]:
        base = {"3": [0.10 + 0.01 * k] * 3, "5": [0.08 + 0.01 * k] * 3}
        worse = {n: [v + 0.05 + 0.002 * k for v in vs] for n, vs in base.items()}
        errors = {"sari": base, "dagger": worse, "authors": base, "authors_bc": worse}
        theirs = {"sari": worse, "dagger": base, "authors": worse, "authors_bc": base}
        return {"errors": errors, "errors_authors_human": theirs}

    table = recognition_table([seed(k) for k in range(4)])
    claims = table["claims"]
    assert claims["authors_below_bc_at_3"]["estimate"] == pytest.approx(-0.053)
    # under their human the roles are swapped: +0.053 m, not below
    swapped = claims["authors_human_authors_below_bc_at_3"]
    assert swapped["estimate"] == pytest.approx(0.053) and not swapped["holds"]
    assert claims["authors_human_sari_below_dagger_at_5"]["estimate"] == pytest.approx(0.053)
    assert table["final_error_m_authors_human"]["dagger"]["3"] == pytest.approx(0.115)


def test_the_arm_stops_for_good_where_their_trial_would_have_ended() -> None:
    from assist.authors.geometry import hand_position
    from study.experiments.authors_human import STOP_DISTANCE, STOP_HEIGHT

    home = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    assert hand_position(home)[2] > STOP_HEIGHT
    model = _Echo()
    goal = home + np.array([0.5 * STOP_DISTANCE, 0, 0, 0, 0, 0, 0])
    lead = JointLead(model, goal, np.random.default_rng(1), dt=0.02)
    lead.reset()
    far = home + np.array([0.3, 0, 0, 0, 0, 0, 0])
    assert np.any(lead.act(far, np.zeros(7))[0])  # far from the goal: the person leads
    # within 0.02 rad of the goal: nothing more, even back far away
    assert not np.any(lead.act(home, np.zeros(7))[0])
    assert not np.any(lead.act(far, np.zeros(7))[0]) and len(model.seen) == 1
    low = home.copy()
    low[1], low[3] = 0.9, -1.2  # leaning forward: the hand low over the table
    assert hand_position(low)[2] < STOP_HEIGHT
    lead.reset()
    assert not np.any(lead.act(low, np.zeros(7))[0])
