"""The authors' recipe: each of their choices against a hand computation, and its switch."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from assist.authors import (
    AuthorsAssistant,
    AuthorsBayes,
    AuthorsBayesConfig,
    AuthorsConfig,
    belief,
    deform,
    hand_position,
    impulse_profile,
)
from assist.authors.samples import discriminator_samples, logged, policy_samples
from assist.data import Interaction
from assist.sari import SariAssistant
from study.protocol import ProtocolError, parse_protocol, protocol_sha256
from study.protocol.assistants import AssistantVariant, learner_config
from study.run.learners import new_learner

ROOT = Path(__file__).resolve().parents[1]
SOURCE = "protocols/x.yaml"


def test_hand_position_at_zero_is_the_pandas_published_geometry() -> None:
    # joints 1-7 at 0: up 0.333 + 0.316 + 0.384, out 0.0825 - 0.0825 + 0.088, then
    # the hand points down 0.2105 m from joint 7's frame
    assert hand_position(np.zeros(7)) == pytest.approx([0.088, 0.0, 1.033 - 0.2105], abs=1e-12)
    # joint 1 turns everything about the vertical axis
    x = hand_position(np.array([math.pi / 2, 0, 0, 0, 0, 0, 0]))
    assert x == pytest.approx([0.0, 0.088, 0.8225], abs=1e-12)


def test_the_deformation_impulse_profile_is_the_first_column_of_the_inverse() -> None:
    # n = 3: A^T A = [[6, -4, 1], [-4, 6, -4], [1, -4, 6]], det 50, first column of the
    # inverse = cofactors (20, 20, 10) / 50
    assert impulse_profile(3) == pytest.approx([0.4, 0.4, 0.2], abs=1e-12)
    piece = np.zeros((3, 7))
    tau = np.arange(7) * 0.01
    once = deform(piece, tau)
    assert once[0] == pytest.approx(0.4 * tau) and once[1] == pytest.approx(0.4 * tau)
    assert np.all(once[2] == 0.0)  # the piece's last waypoint stays
    assert deform(once, tau)[:2] == pytest.approx(np.vstack([0.8 * tau, 0.8 * tau]))


def _line(n: int, dt: float = 0.02, task: str = "notepad") -> Interaction:
    q = np.zeros((n, 7))
    q[:, 0] = 0.01 * np.arange(n)
    q[:, 3] = -1.5
    return Interaction(q=q, a_h=np.zeros((n, 7)), task=task, dt=dt)


def test_the_label_is_the_lookahead_displacement_from_a_noisy_current_state() -> None:
    cfg = AuthorsConfig(label_copies=3)
    inter = _line(61)  # dt 0.02: every 5th step is logged, 13 logged states, 0.05 rad apart
    q = logged(inter, cfg.log_period)
    assert len(q) == 13 and q[1, 0] == pytest.approx(0.05)
    inputs, states, labels = policy_samples([inter], cfg, np.random.default_rng(4))
    assert len(labels) == (13 - 5) * 3
    noise = np.random.default_rng(4).normal(0.0, 0.05, size=(8 * 3, 7))
    expected = np.repeat(q[5:] - q[:-5], 3, axis=0) - noise
    assert labels == pytest.approx(expected, abs=1e-12)
    assert inputs[:, :7] == pytest.approx(np.broadcast_to(q[0], (24, 7)))  # the start pose
    assert inputs[:, 7:] == pytest.approx(states)


def test_negatives_are_each_half_bent_twice_by_one_impulse_with_the_start_kept() -> None:
    cfg = AuthorsConfig()
    inter = _line(61)
    rows, classes = discriminator_samples([inter], cfg, np.random.default_rng(0))
    # 13 positives, halves of 7 and 6 states, each bent twice: 26 negatives
    assert (classes == 0).sum() == 13 and (classes == 1).sum() == 26
    start = hand_position(inter.q[0])
    assert rows[:, :3] == pytest.approx(np.broadcast_to(start, (39, 3)))
    q = logged(inter, cfg.log_period)
    tau = np.random.default_rng(0).uniform(-0.05, 0.05, size=7)
    twice = deform(deform(q[:7], tau), tau)
    assert rows[13 + 7 : 13 + 14, 3:] == pytest.approx(hand_position(twice), abs=1e-12)


def test_the_belief_is_the_detour_ratio_with_a_uniform_prior() -> None:
    start = np.zeros(3)
    x = np.array([0.3, 0.0, 0.0])
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    # goal 1: detour 0.3 + 0.7 - 1 = 0; goal 2: 0.3 + sqrt(0.09 + 1) - 1
    d2 = 0.3 + math.sqrt(1.09) - 1.0
    expected = np.array([1.0, math.exp(-d2)]) / (1.0 + math.exp(-d2))
    assert belief(x, start, goals, 1.0) == pytest.approx(expected, abs=1e-12)


class _Line:
    """Kinematics of a point that is where the first three joints say (a test double)."""

    def position(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(q[:3], dtype=float)

    def velocity(self, q: np.ndarray, a: np.ndarray) -> np.ndarray:
        return np.asarray(a[:3], dtype=float)

    def to_joint(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.r_[v, np.zeros(4)]


def test_bayes_is_human_only_for_two_seconds_then_blends_its_capped_belief() -> None:
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    bayes = AuthorsBayes(goals, ["a", "b"], AuthorsBayesConfig(), _Line(), dt=0.5)
    q = np.zeros(7)
    betas = []
    for k in range(6):
        q[0] = 0.1 * k  # along goal a: the belief in it rises above the cap
        a_r, beta = bayes.act(q.copy(), np.zeros(7))
        betas.append(beta)
    assert betas[:4] == [0.0] * 4  # steps at 0, 0.5, 1.0 and 1.5 s
    b = belief(np.array([0.4, 0, 0]), np.zeros(3), goals, 1.0)
    assert betas[4] == pytest.approx(min(0.75, b.max()), abs=1e-12)
    b = belief(np.array([0.5, 0, 0]), np.zeros(3), goals, 1.0)
    assert betas[5] == pytest.approx(min(0.75, b.max()), abs=1e-12)
    assert a_r[:3] == pytest.approx([0.07, 0.0, 0.0])  # clip(g - x, +-0.07) per axis


def _fitted(**overrides: Any) -> AuthorsAssistant:
    cfg = AuthorsConfig(epochs=3, **overrides)
    assistant = AuthorsAssistant(cfg)
    assistant.fit([_line(150), _line(120, task="tape")])
    return assistant


def test_the_learned_assistant_is_human_only_for_two_seconds_and_scales_its_proposal() -> None:
    fast, slow = _fitted(), _fitted(gain=1.0)
    q = _line(150).q
    for assistant in (fast, slow):
        assistant.reset()
    betas = []
    for k in range(110):
        a_fast, beta = fast.act(q[k], np.zeros(7))
        a_slow, _ = slow.act(q[k], np.zeros(7))
        assert a_fast == pytest.approx(2.5 * a_slow, rel=1e-12)
        betas.append(beta)
    assert betas[:100] == [0.0] * 100  # 2 s at dt 0.02
    _, seen = fast.proposal(q[100])
    assert betas[100] == seen and 0.0 < seen < 1.0


def test_a_checkpoint_acts_as_the_assistant_it_was_saved_from(tmp_path: Path) -> None:
    assistant = _fitted()
    again = AuthorsAssistant.load(assistant.save(tmp_path / "m.pt"))
    q = _line(150).q[40]
    assistant.reset(), again.reset()
    assert again.act(q, np.zeros(7))[0] == pytest.approx(assistant.act(q, np.zeros(7))[0])


def _variant(**fields: Any) -> AssistantVariant:
    return AssistantVariant.model_validate(fields)


def test_recipe_authors_gives_each_kind_the_authors_config() -> None:
    assert learner_config("sari", recipe="authors") == AuthorsConfig()
    assert learner_config("dagger", recipe="authors") == AuthorsConfig(policy="state")
    assert learner_config("dropout", recipe="authors") == AuthorsConfig(dropout=0.1)
    assert learner_config("bayes", recipe="authors") == AuthorsBayesConfig()
    one = learner_config("sari", {"gain": 1.0, "lookahead": 3}, recipe="authors")
    assert one == AuthorsConfig(gain=1.0, lookahead=3)
    learner = new_learner(_variant(kind="sari", recipe="authors"), 7, {"sari": {"steps": 1}})
    assert isinstance(learner, AuthorsAssistant) and learner.config.seed == 7


def _protocol(variant: dict[str, Any]) -> dict[str, Any]:
    return {
        "study": "t",
        "version": "1",
        "participants": {"simulated": {"count": 1}},
        "assistants": {"v": variant},
        "phases": [
            {
                "name": "p",
                "tasks": ["notepad"],
                "conditions": ["v"],
                "known_goals": ["notepad"],
                "trials_per_task": 1,
            }
        ],
    }


@pytest.mark.parametrize(
    ("variant", "expected"),
    [
        (
            {"kind": "sari", "recipe": "theirs"},
            "assistants.v.recipe: unknown recipe 'theirs' (known: sari, authors)",
        ),
        (
            {"kind": "sari", "recipe": "authors", "config": {"encoder_input": "history"}},
            "assistants.v.config.encoder_input: out of range for AuthorsConfig (got 'history')",
        ),
        (
            {"kind": "sari", "recipe": "authors", "config": {"steps": 10}},
            "assistants.v.config.steps: unknown field (known: log_period, lookahead,",
        ),
        (
            {"kind": "bayes", "recipe": "authors", "config": {"cap": 2}},
            "assistants.v.config.cap: out of range for AuthorsBayesConfig (got 2.0)",
        ),
        ({"kind": "noassist", "recipe": "authors"}, "assistants.v.recipe: a noassist assistant"),
    ],
)
def test_validate_refuses_a_bad_recipe_or_choice_naming_its_key_path(
    variant: dict[str, Any], expected: str
) -> None:
    with pytest.raises(ProtocolError) as info:
        parse_protocol(_protocol(variant), SOURCE)
    assert f"{SOURCE}: {expected}" in str(info.value), str(info.value)


def test_the_default_recipe_leaves_every_recorded_protocol_and_learner_as_it_was() -> None:
    for name in ("paper.yaml", "ablation.yaml", "smoke.yaml", "demo.yaml"):
        raw = yaml.safe_load((ROOT / "protocols" / name).read_text())
        protocol = parse_protocol(raw, name)
        assert "recipe" not in str(protocol.model_dump().get("assistants", {}))
        explicit = dict(raw)
        explicit["assistants"] = {
            k: {**v, "recipe": "sari"} for k, v in raw.get("assistants", {}).items()
        }
        assert protocol_sha256(parse_protocol(explicit, name)) == protocol_sha256(protocol)
    learner = new_learner(_variant(kind="sari"), 3, {"sari": {"steps": 5}})
    assert isinstance(learner, SariAssistant)
    assert learner.config == learner_config("sari", {"steps": 5, "seed": 3})


def test_the_recognition_table_decides_the_authors_rows_on_their_own_seeds() -> None:
    from study.experiments.recognition import recognition_table

    def seed(k: int) -> dict[str, Any]:
        base = {"3": [0.10 + 0.01 * k] * 3, "5": [0.08 + 0.01 * k] * 3}
        worse = {n: [v + 0.05 + 0.002 * k for v in vs] for n, vs in base.items()}
        return {"errors": {"sari": base, "dagger": worse, "authors": base, "authors_bc": worse}}

    table = recognition_table([seed(k) for k in range(4)])
    claims = table["claims"]
    # authors' Ours is 0.05 + 0.002 k below their BC on every seed: a mean difference
    # of -0.053 m, and 2 cm better with 5 demonstrations than with 3
    assert claims["authors_below_bc_at_3"]["estimate"] == pytest.approx(-0.053)
    assert claims["authors_improves_with_demos"]["estimate"] == pytest.approx(-0.02)
    assert table["final_error_m"]["authors_bc"]["5"] == pytest.approx(0.08 + 0.015 + 0.053)
    older = recognition_table(
        [
            {"errors": {"sari": base, "dagger": base}}
            for base in [seed(0)["errors"]["sari"], seed(1)["errors"]["sari"]]
        ]
    )
    assert "authors_below_bc_at_3" not in older["claims"]
