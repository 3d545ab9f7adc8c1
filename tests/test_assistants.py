"""Assistant variants as protocol conditions: validation, resolution, the assistant that runs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
import yaml

from assist.arbitration import Arbiter, ArbitrationConfig
from assist.dagger import DAgger
from assist.networks import MLP, Encoder
from assist.sari import SariAssistant
from assist.sari.training import discriminator_inputs
from assist.steps import Steps
from study.protocol import ProtocolError, describe, load_protocol, parse_protocol, protocol_sha256
from study.protocol.assistants import BUILTIN, KINDS, learner_config
from study.run.learners import new_learner

ROOT = Path(__file__).resolve().parents[1]
ABLATION = ROOT / "protocols" / "ablation.yaml"
SOURCE = "protocols/x.yaml"


def _protocol(assistants: dict[str, Any], conditions: list[str] | None = None) -> dict[str, Any]:
    """Demonstrations, then a phase of ``conditions`` (default: every variant and noassist)."""
    return {
        "study": "t",
        "version": "1",
        "participants": {"simulated": {"count": 2}},
        "assistants": assistants,
        "phases": [
            {
                "name": "demos",
                "tasks": ["notepad"],
                "conditions": ["noassist"],
                "trials_per_task": 1,
            },
            {
                "name": "test",
                "tasks": ["notepad"],
                "conditions": conditions or list(dict.fromkeys([*assistants, "noassist"])),
                "trials_per_task": 1,
                "known_goals": ["notepad"],
            },
        ],
    }


def _error(assistants: dict[str, Any], conditions: list[str] | None = None) -> str:
    with pytest.raises(ProtocolError) as info:
        parse_protocol(_protocol(assistants, conditions), SOURCE)
    message = str(info.value)
    assert "\n" not in message and "pydantic" not in message.lower(), message
    return message


NOGATE = {"kind": "sari", "config": {"arbitration": {"agreement_window": 0}}}

BAD = [
    (
        {"x": {"kind": "sary"}},
        "assistants.x.kind: unknown kind 'sary' (known: sari, dagger, dropout, bayes, noassist)",
    ),
    ({"x": {"kind": "sari", "config": {"stepz": 3}}}, "assistants.x.config.stepz: unknown field"),
    (
        {"nogate": {"kind": "sari", "config": {"arbitration": {"agreement_windw": 0}}}},
        "assistants.nogate.config.arbitration.agreement_windw: unknown field (known: gain, ",
    ),
    (
        {"x": {"kind": "sari", "config": {"arbitration": {"agreement_window": -1}}}},
        "assistants.x.config.arbitration.agreement_window: out of range for ArbitrationConfig "
        "(got -1)",
    ),
    (
        {"x": {"kind": "sari", "config": {"arbitration": {"confidence": "sure"}}}},
        "assistants.x.config.arbitration.confidence: out of range for ArbitrationConfig "
        "(got 'sure')",
    ),
    (
        {"x": {"kind": "sari", "config": {"steps": "many"}}},
        "assistants.x.config.steps: expected a whole number, got 'many'",
    ),
    (
        {"x": {"kind": "sari", "config": {"disc_residual": 0}}},
        "assistants.x.config.disc_residual: expected true or false, got 0",
    ),
    (
        {"x": {"kind": "sari", "config": {"deform": {"magnitude": [0.1]}}}},
        "assistants.x.config.deform.magnitude: expected a list of 2",
    ),
    (
        {"x": {"kind": "sari", "config": {"arbitration": 3}}},
        "assistants.x.config.arbitration: expected a mapping, got 3",
    ),
    (
        {"x": {"kind": "dagger", "config": {"beta": 2.0}}},
        "assistants.x.config.beta: out of range for DaggerConfig",
    ),
    ({"x": {"kind": "noassist", "config": {"gain": 1}}}, "assistants.x.config.gain: a noassist"),
    ({"x": {"kind": "sari", "config": {"seed": 3}}}, "assistants.x.config.seed: set by the runner"),
    ({"x": {"kind": "bayes", "scope": "task"}}, "assistants.x.scope: a bayes assistant learns"),
    ({"x": {"kind": "sari", "scope": "phase"}}, "assistants.x.scope: unknown scope 'phase'"),
    ({"x": {"kind": "sari", "colour": "red"}}, "assistants.x: unknown key 'colour' (known: kind"),
    ({"sari_all": NOGATE}, "assistants.sari_all: 'sari_all' is a built-in condition"),
    ({"noassist": {"kind": "noassist"}}, "assistants.noassist: 'noassist' is a built-in"),
]


@pytest.mark.parametrize(("assistants", "expected"), BAD)
def test_a_bad_variant_is_refused_naming_its_key_path(
    assistants: dict[str, Any], expected: str
) -> None:
    message = _error(assistants)
    assert message.startswith(f"{SOURCE}: assistants."), message
    assert expected in message, message


def test_every_kind_is_known_and_every_builtin_condition_is_a_variant() -> None:
    assert {v.kind for v in BUILTIN.values()} == set(KINDS)
    assert BUILTIN["sari_task"].scope == "task" and BUILTIN["sari_all"].scope == "all"


def test_a_phase_condition_must_be_built_in_or_a_variant() -> None:
    message = _error({"nogate": NOGATE}, ["nogat", "noassist"])
    assert "phases[1].conditions[0]: unknown condition 'nogat' (known: noassist, " in message
    assert message.endswith("dropout, nogate)"), message


def test_a_bayes_variant_needs_known_goals() -> None:
    data = _protocol({"b2": {"kind": "bayes", "config": {"rationality": 50.0}}})
    del data["phases"][1]["known_goals"]
    with pytest.raises(ProtocolError, match=r"phases\[1\].known_goals: required when 'b2'"):
        parse_protocol(data, SOURCE)


def test_a_variant_is_treated_as_its_kind_by_the_data_check() -> None:
    data = _protocol({"nogate": NOGATE, "alone": {"kind": "noassist"}})
    data["phases"] = data["phases"][1:]  # no demonstrations: a model has nothing to learn from
    data["phases"][0]["conditions"] = ["alone", "nogate"]
    with pytest.raises(ProtocolError, match=r"conditions\[1\]: 'nogate' needs a learned model"):
        parse_protocol(data, SOURCE)
    data["phases"][0]["conditions"] = ["alone"]
    protocol = parse_protocol(data, SOURCE)
    assert protocol.scope_of(protocol.phases[0], "alone") is None


def test_scope_of_a_variant_is_its_own_or_the_phases() -> None:
    protocol = parse_protocol(
        _protocol({"nogate": NOGATE, "nogate_task": {**NOGATE, "scope": "task"}}), SOURCE
    )
    phase = protocol.phases[1]
    assert protocol.scope_of(phase, "nogate") == phase.data_scope == "all"
    assert protocol.scope_of(phase, "nogate_task") == "task"
    assert protocol.scope_of(phase, "bayes") is None


def test_learner_config_applies_nested_layers_later_winning() -> None:
    config = learner_config(
        "sari",
        {"steps": 5, "arbitration": {"gain": 2.0, "warmup": 3}},
        {"arbitration": {"agreement_window": 0}, "deform": {"magnitude": [0.1, 0.2]}},
    )
    assert config.steps == 5
    assert config.arbitration == ArbitrationConfig(gain=2.0, warmup=3, agreement_window=0)
    assert config.deform.magnitude == (0.1, 0.2)
    assert isinstance(config.recipe.lr, float)
    assert learner_config("noassist") is None


def test_a_variant_changes_the_assistant_that_runs() -> None:
    protocol = parse_protocol(
        _protocol(
            {
                "nogate": NOGATE,
                "fixed": {"kind": "sari", "config": {"arbitration": {"confidence": "fixed"}}},
                "nores": {"kind": "sari", "config": {"disc_residual": False}},
                "wide": {"kind": "dagger", "config": {"hidden": 8}},
            }
        ),
        SOURCE,
    )
    train = {"sari": {"steps": 7}}
    nogate = new_learner(protocol.variant("nogate"), 11, train)
    assert isinstance(nogate, SariAssistant)
    assert nogate.arbiter.config.agreement_window == 0
    assert nogate.config.steps == 7 and nogate.config.seed == 11
    shipped = new_learner(protocol.variant("sari"), 11, train)
    assert isinstance(shipped, SariAssistant)
    assert shipped.arbiter.config == ArbitrationConfig()
    fixed = new_learner(protocol.variant("fixed"), 0, {})
    assert isinstance(fixed, SariAssistant) and fixed.arbiter.config.confidence == "fixed"
    nores = new_learner(protocol.variant("nores"), 0, {})
    assert isinstance(nores, SariAssistant) and not nores.config.disc_residual
    wide = new_learner(protocol.variant("wide"), 0, {})
    assert isinstance(wide, DAgger) and wide.config.hidden == 8


def test_fixed_confidence_is_one_whatever_the_discriminator_says() -> None:
    cfg = ArbitrationConfig(confidence="fixed", warmup=0, agreement_window=0)
    arbiter = Arbiter(cfg)
    expected = min(cfg.beta_max, cfg.gain * (1.0 - cfg.offset))
    for c in (0.0, 0.2, 0.9, float("nan")):
        assert arbiter.step(c, True) == pytest.approx(expected)
    learned = Arbiter(ArbitrationConfig(warmup=0, agreement_window=0))
    assert learned.step(0.0, True) == 0.0
    gated = Arbiter(ArbitrationConfig(confidence="fixed", warmup=0))
    for _ in range(200):  # the person keeps pushing against the robot: the gate shuts
        beta = gated.step(0.0, True, cosine=-1.0)
    assert beta == 0.0


def test_without_the_residual_the_discriminator_sees_zeros_there() -> None:
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    n, feats, latent = 6, 9, 2
    data = Steps(
        features=rng.normal(size=(n, feats)).astype(np.float32),
        q=rng.normal(size=(n, 7)).astype(np.float32),
        a=rng.normal(size=(n, 7)).astype(np.float32),
        active=np.ones(n, dtype=bool),
        start=np.zeros(n, dtype=np.int64),
    )
    encoder, decoder = Encoder(feats, latent, 8), MLP([7 + latent, 8, 7])
    full = discriminator_inputs(encoder, decoder, data)
    bare = discriminator_inputs(encoder, decoder, data, residual=False)
    assert full.shape == bare.shape == (n, feats + 21)
    assert torch.equal(full[:, :-7], bare[:, :-7])
    assert torch.count_nonzero(bare[:, -7:]) == 0 and torch.count_nonzero(full[:, -7:]) > 0


def test_the_ablation_protocol_runs_every_variant_in_known_learn_and_revisit() -> None:
    protocol = load_protocol(ABLATION)
    # the windowed and no-residual variants were measured in an earlier run and left out
    # to keep the protocol's cost down (docs/ablation.md); the authors' choices run in
    # known and learn only
    variants = ("sari_nogate", "sari_gateonly")
    learned_only = ("sari_nolabels", "sari_positions", "sari_start2s", "sari_neghome")
    for name in ("known", "learn"):
        phase = protocol.phase(name)
        assert {"sari", *variants, *learned_only} <= set(phase.conditions)
        assert not phase.share_data
    revisit = protocol.phase("revisit").conditions
    for v in variants:
        assert {f"{v}_task", f"{v}_all"} <= set(revisit)
        assert protocol.variant(f"{v}_all").scope == "all"
    assert protocol.variant("sari_nogate").config["arbitration"] == {"agreement_window": 0}
    assert protocol.variant("sari_gateonly").config["arbitration"]["confidence"] == "fixed"
    names = [h.name for h in protocol.plan.hypotheses]
    for v in learned_only:
        assert {f"H1_{v[5:]}", f"H2_{v[5:]}"} <= set(names)
    for short in ("nogate", "gateonly"):
        assert {f"H1_{short}", f"H2_{short}", f"H3_{short}"} <= set(names)
        h3 = protocol.plan.hypothesis(f"H3_{short}")
        assert (h3.new, h3.reference) == (f"sari_{short}_all", f"sari_{short}_task")
        assert (
            protocol.plan.hypothesis(f"H2_{short}").decision.margin
            == protocol.plan.hypothesis("H2").decision.margin
        )
    text = describe(protocol)
    assert "assistant sari_nogate: sari: " in text and "arbitration.agreement_window=0" in text


def test_a_protocol_without_variants_dumps_and_hashes_as_before() -> None:
    protocol = load_protocol(ROOT / "protocols" / "paper.yaml")
    dumped = protocol.model_dump(mode="json")
    assert "assistants" not in dumped
    assert all("share_data" not in p for p in dumped["phases"])
    ablation = load_protocol(ABLATION).model_dump(mode="json")
    assert ablation["assistants"]["sari_nogate"]["kind"] == "sari"
    assert ablation["phases"][1]["share_data"] is False


def test_the_resolved_variants_round_trip_through_json() -> None:
    protocol = load_protocol(ABLATION)
    again = parse_protocol(protocol.model_dump(mode="json"), "meta.json")
    assert again.assistants == protocol.assistants
    assert protocol_sha256(again) == protocol_sha256(protocol)


def test_sari_validate_refuses_a_bad_variant_naming_the_key_path(tmp_path: Path) -> None:
    data = yaml.safe_load(ABLATION.read_text())
    data["assistants"]["sari_nogate"]["config"]["arbitration"] = {"agreement_windw": 0}
    path = tmp_path / "x.yaml"
    path.write_text(yaml.safe_dump(data))
    sari = Path(sys.executable).with_name("sari")
    out = subprocess.run([str(sari), "validate", str(path)], capture_output=True, text=True)
    assert out.returncode != 0
    expected = f"{path}: assistants.sari_nogate.config.arbitration.agreement_windw: unknown field"
    assert expected in out.stderr + out.stdout


def test_a_run_records_the_variants_and_fits_the_variants_model(tmp_path: Path) -> None:
    from analysis.load import load
    from analysis.report.variants import labels_of
    from study.run.runner import run

    data = _protocol({"nogate": {**NOGATE, "label": "No gate"}, "alone": {"kind": "noassist"}})
    data["phases"][1]["conditions"] = ["nogate", "alone"]
    data["phases"][1]["share_data"] = False
    protocol = parse_protocol(data, SOURCE)
    train = {"sari": {"steps": 20, "disc_steps": 5, "warm_steps": 5}}
    folder = run(protocol, tmp_path / "run", participants=1, seed=2, train=train)
    meta = json.loads((folder / "meta.json").read_text())
    again = parse_protocol(meta["protocol"], "meta.json")
    assert again.assistants == protocol.assistants
    assert meta["protocol_sha256"] == protocol_sha256(again)  # the count is the run's
    model = json.loads((folder / "models" / "S01" / "0.json").read_text())
    assert model["config"]["arbitration"]["agreement_window"] == 0
    assert model["config"]["steps"] == 20
    recorded = load(folder)
    test = recorded.trials[recorded.trials["phase"] == "test"]
    assert list(test["condition"]) == ["nogate", "alone"]
    assert labels_of(recorded.protocol)["nogate"] == "No gate"
