"""The protocol's survey responder section, and the demo protocol against the paper's."""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
from pathlib import Path

import pytest
import yaml

from analysis.plan import LearningRule
from study.protocol import ProtocolError, load_protocol, parse_protocol, protocol_sha256

ROOT = Path(__file__).resolve().parent.parent
PAPER, DEMO = ROOT / "protocols" / "paper.yaml", ROOT / "protocols" / "demo.yaml"


def _paper_data() -> dict:
    return yaml.safe_load(PAPER.read_text())


@pytest.mark.parametrize(
    ("responder", "match"),
    [
        ({"model": "gauss"}, r"survey\.responder\.model"),
        ({"model": "experience", "noise_sd": -0.5}, r"survey\.responder\.noise_sd"),
        ({"model": "experience", "bias": 1.0}, r"unknown key 'bias' \(known: model, bias_sd"),
    ],
)
def test_a_bad_responder_is_refused_naming_its_key(responder: dict, match: str) -> None:
    data = _paper_data()
    data["survey"]["responder"] = responder
    with pytest.raises(ProtocolError, match=match):
        parse_protocol(data, "x.yaml")


def test_the_experience_responder_refuses_a_scale_it_has_no_model_of() -> None:
    data = _paper_data()
    data["survey"]["scales"]["fun"] = 2
    with pytest.raises(ProtocolError, match=r"survey\.scales\.fun: .*no model of scale 'fun'"):
        parse_protocol(data, "x.yaml")
    data["survey"]["responder"] = {"model": "uniform"}
    assert parse_protocol(data, "x.yaml").survey is not None  # uniform answers any scale


def test_the_default_responder_is_uniform_and_hashes_as_before_it_existed() -> None:
    data = _paper_data()
    del data["survey"]["responder"]
    protocol = parse_protocol(data)
    assert protocol.survey is not None and protocol.survey.responder.config().model == "uniform"
    dumped = protocol.model_dump(mode="json")
    dumped["survey"].pop("responder")
    text = json.dumps(dumped, sort_keys=True, separators=(",", ":"))
    assert protocol_sha256(protocol) == hashlib.sha256(text.encode()).hexdigest()
    assert protocol_sha256(load_protocol(PAPER)) != protocol_sha256(protocol)


def test_the_paper_protocol_uses_the_experience_responder() -> None:
    survey = load_protocol(PAPER).survey
    assert survey is not None and survey.synthetic
    assert survey.responder.model == "experience"


def test_the_demo_plan_needs_no_more_participants_than_the_demo_runs() -> None:
    demo = load_protocol(DEMO)
    count = demo.participants.count
    assert count >= 8
    for h in demo.plan.hypotheses:
        assert h.min_complete <= count, h.name
        assert h.min_complete >= 6, h.name  # the Wilcoxon sensitivity test can reach p < .025


def test_the_demo_is_the_paper_protocol_with_fewer_trials() -> None:
    demo, paper = load_protocol(DEMO), load_protocol(PAPER)
    assert demo.participants.simulated == paper.participants.simulated.model_copy(
        update={"count": demo.participants.count}
    )
    assert demo.survey == paper.survey
    assert demo.interface == paper.interface and demo.scene == paper.scene
    for d, p in zip(demo.phases, paper.phases, strict=True):
        assert d.model_copy(update={"trials_per_task": 0, "retrain_every": 0}) == p.model_copy(
            update={"trials_per_task": 0, "retrain_every": 0}
        )
    for d, p in zip(demo.plan.hypotheses, paper.plan.hypotheses, strict=True):
        changed = {"min_complete", "min_complete_reason"}
        same = {f.name: getattr(p, f.name) for f in dataclasses.fields(p) if f.name in changed}
        if isinstance(d.decision, LearningRule):  # and the rounds
            same["decision"] = dataclasses.replace(d.decision, rounds=p.decision.rounds)
        assert dataclasses.replace(d, **same) == p, d.name
    # H2's rounds are the learn phase's refits: one model per round
    h2 = next(h for h in demo.plan.hypotheses if h.rule == "learning")
    learn = demo.phase(h2.phase)
    rounds = h2.decided_by(LearningRule).rounds
    assert rounds.size == learn.retrain_every
    assert rounds.size * rounds.count == learn.trials_per_task


def test_sari_demo_runs_the_demo_protocol(tmp_path: Path, monkeypatch, capsys) -> None:
    import study.commands.study as commands
    import study.run.runner as runner

    ran = {}

    def fake_run(protocol, out, **kwargs):
        ran["protocol"] = Path(protocol)
        return Path(out)

    def fake_report(folder, plan=None):
        report = Path(folder) / "report" / "index.html"
        report.parent.mkdir(parents=True)
        stats = {"plan": {"sha256": "0" * 64, "note": "registered"}, "hypotheses": []}
        stats["hypotheses"].append({"hypothesis": "H1", "verdict": "supported"})
        (report.parent / "stats.json").write_text(json.dumps(stats))
        return report

    monkeypatch.setattr(runner, "run", fake_run)
    monkeypatch.setattr(commands, "_write_report", fake_report)
    args = argparse.Namespace(out=str(tmp_path / "demo"), workers=2, seed=None)
    assert commands.demo(args) == 0
    assert ran["protocol"] == DEMO
    assert "H1: supported" in capsys.readouterr().out
