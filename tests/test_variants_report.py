"""The analysis of a run with assistant variants: labels, hypotheses on them, the report section."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from support.smoke_run import study_trials, write_study_run, write_trials

from analysis.errors import AnalysisError
from analysis.figures import variants_figure
from analysis.hypotheses import evaluate
from analysis.load import load
from analysis.plan import (
    AnalysisPlan,
    PlanError,
    ReturnBar,
    default_plan,
    plan_from_mapping,
    plan_sha256,
    plan_to_mapping,
)
from analysis.report import write_report
from analysis.report.variants import (
    families,
    labels_of,
    ratio_ci,
    variants_record,
    wilson,
)

N = 6
VARIANT = "sari_nogate"


def _variant_plan() -> AnalysisPlan:
    base = tuple(replace(h, min_complete=N) for h in default_plan().hypotheses)
    h2 = next(h for h in base if h.name == "H2")
    return AnalysisPlan((*base, replace(h2, name="H2_nogate", new=VARIANT)))


@pytest.fixture(scope="module")
def variant_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The synthetic paper study plus a no-gate variant in learn, 25 % costlier in round 1.

    (A trial's input time cannot exceed its duration: the first repetition is capped.)
    """
    folder = write_study_run(tmp_path_factory.mktemp("variants") / "run", participants=N)
    trials = study_trials(N, 0)
    extra = trials[(trials["phase"] == "learn") & (trials["condition"] == "sari")].copy()
    extra["condition"] = VARIANT
    extra["trial"] = extra["trial"] + 1000
    extra["trial_id"] = "learn-" + extra["trial"].map("{:04d}".format)
    slow = extra["repetition"] < 3
    extra.loc[slow, "input_time_s"] = extra.loc[slow, "input_time_s"] * 1.25
    extra.loc[slow & (extra["participant"] == "S01"), "success"] = 0.0
    write_trials(folder, pd.concat([trials, extra], ignore_index=True))
    meta = json.loads((folder / "meta.json").read_text())
    meta["protocol"]["phases"][2]["conditions"] = ["sari", VARIANT, "noassist"]
    meta["protocol"]["assistants"] = {
        VARIANT: {"kind": "sari", "config": {"arbitration": {"agreement_window": 0}}, "label": None}
    }
    plan = _variant_plan()
    meta["protocol"]["analysis"] = plan_to_mapping(plan)
    meta["plan_sha256"] = plan_sha256(plan)
    (folder / "meta.json").write_text(json.dumps(meta))
    return folder


def test_a_variant_is_labelled_by_its_name_or_label() -> None:
    protocol = {
        "phases": [{"conditions": ["sari", "v1", "v2"]}],
        "assistants": {"v1": {"kind": "sari"}, "v2": {"kind": "sari", "label": "Gate only"}},
    }
    assert labels_of(protocol) == {"sari": "sari", "v1": "v1", "v2": "Gate only"}


def test_hypotheses_group_into_families_by_name() -> None:
    grouped = families(_variant_plan())
    assert set(grouped) == {"", "nogate"}
    assert set(grouped[""]) == {"H1", "H2", "H3"} and set(grouped["nogate"]) == {"H2"}


def test_the_ratio_interval_covers_the_ratio_and_is_reproducible() -> None:
    rng = np.random.default_rng(3)
    ref = pd.Series(rng.uniform(0.7, 0.9, 8), index=[f"S{i}" for i in range(8)])
    new = ref * 1.5 + rng.normal(0, 0.02, 8)
    ratio, low, high, n = ratio_ci(new, ref, seed=1)
    assert n == 8 and low < ratio < high and 1.4 < ratio < 1.6
    assert ratio_ci(new, ref, seed=1) == (ratio, low, high, n)
    assert math.isnan(ratio_ci(new[:1], ref[:1], seed=1)[1])


def test_wilson_interval_of_known_proportions() -> None:
    low, high = wilson(10, 10)
    assert high == pytest.approx(1.0) and low == pytest.approx(0.7225, abs=1e-3)
    low, high = wilson(5, 10)
    assert low < 0.5 < high and low == pytest.approx(0.2366, abs=1e-3)


def test_a_hypothesis_on_a_variant_is_evaluated(variant_run: Path) -> None:
    run = load(variant_run)
    results = {str(r.hypothesis): r for r in evaluate(run.trials, None, plan=_variant_plan())}
    assert results["H2"].verdict == "supported"
    # round 1 costs about 1.25 x No Assist: above H2's margin of 1.2
    assert results["H2_nogate"].verdict == "not supported"
    assert results["H2_nogate"].summary.startswith("H2_nogate not supported")


def test_the_record_holds_each_familys_verdicts_and_round_1_bar(variant_run: Path) -> None:
    run = load(variant_run)
    plan = _variant_plan()
    results = list(evaluate(run.trials, None, plan=plan))
    record = variants_record(run, plan, results)
    assert record is not None
    rows = {f["family"]: f for f in record["families"]}
    assert rows["shipped"]["verdicts"]["H2"] == "supported"
    assert rows["nogate"]["verdicts"] == {"H2": "not supported"}
    shipped, nogate = rows["shipped"]["round1"], rows["nogate"]["round1"]
    assert nogate["ratio"] > 1.2 and nogate["ratio"] > 1.15 * shipped["ratio"]
    assert nogate["ratio_low"] < nogate["ratio"] < nogate["ratio_high"]
    assert shipped["success"] == 1.0 and shipped["bar_met"]
    # S01's 6 round-1 trials failed, of 6 participants x 2 tasks x 3 repetitions
    assert nogate["success"] == pytest.approx(30 / 36) and not nogate["bar_met"]
    learn = [e for e in record["effort"] if e["phase"] == "learn" and e["condition"] == VARIANT]
    assert [e["round"] for e in learn] == [1, 2, 3]
    na = [e for e in record["effort"] if e["phase"] == "learn" and e["condition"] == "noassist"]
    assert [e["round"] for e in na] == [1, 2, 3] and na[0]["low"] < na[0]["mean"]
    known = [e for e in record["effort"] if e["phase"] == "known"]
    assert {e["round"] for e in known} == {None}


def test_the_bar_comes_from_the_registered_plan(variant_run: Path) -> None:
    run = load(variant_run)
    plan = _variant_plan()
    results = list(evaluate(run.trials, None, plan=plan))
    default = variants_record(run, plan, results)
    assert default is not None and default["bar"] == {"ratio": 1.1, "success": 0.95}
    nogate = next(f for f in default["families"] if f["family"] == "nogate")["round1"]
    # a bar the no-gate variant meets: above its ratio, below its success rate
    lenient = ReturnBar(ratio=nogate["ratio"] + 0.01, success=nogate["success"] - 0.01)
    record = variants_record(run, replace(plan, return_bar=lenient), results)
    assert record is not None and record["bar"] == {
        "ratio": lenient.ratio,
        "success": lenient.success,
    }
    assert next(f for f in record["families"] if f["family"] == "nogate")["round1"]["bar_met"]


def test_a_default_bar_is_left_out_of_the_plan_mapping_and_its_hash() -> None:
    plan = _variant_plan()
    assert "return_bar" not in plan_to_mapping(plan)
    moved = replace(plan, return_bar=ReturnBar(ratio=1.2))
    mapping = plan_to_mapping(moved)
    assert mapping["return_bar"] == {"ratio": 1.2, "success": 0.95}
    assert plan_from_mapping(mapping) == moved
    assert plan_from_mapping({**mapping, "return_bar": {}}) == plan
    assert plan_sha256(moved) != plan_sha256(plan)
    with pytest.raises(PlanError, match=r"return_bar\.success: must lie in \[0, 1\]"):
        plan_from_mapping({**mapping, "return_bar": {"success": 1.5}})


def test_a_run_without_variants_has_no_section(tmp_path: Path) -> None:
    run = load(write_study_run(tmp_path / "plain", participants=N, plan=True))
    assert variants_record(run, default_plan(), []) is None


def test_the_report_renders_the_section_and_stats_json_holds_it(variant_run: Path) -> None:
    index = write_report(variant_run)
    page = index.read_text()
    assert '<h2 id="variants">Assistant variants</h2>' in page
    assert "round-1 effort / noassist" in page and VARIANT in page
    stats = json.loads((index.parent / "stats.json").read_text())
    assert {f["family"] for f in stats["variants"]["families"]} == {"shipped", "nogate"}


def test_the_variants_figure_draws_a_line_per_assistant(variant_run: Path) -> None:
    fig = variants_figure(load(variant_run), labels={VARIANT: "No gate"})
    ax = fig.axes[0]
    names = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sorted(names) == ["No gate", "noassist", "sari"]
    assert len(ax.containers) == 2  # an error-bar line per assisted condition


def test_a_table_without_a_column_the_section_reads_is_said_not_to_crash(
    variant_run: Path,
) -> None:
    from analysis.report.variants import variants_html

    run = load(variant_run)
    broken = replace(run, trials=run.trials.drop(columns=["repetition"]))
    with pytest.raises(AnalysisError, match="lacks columns \\['repetition'\\]"):
        variants_record(broken, _variant_plan(), [])
    assert "Not computed: the trials table lacks columns" in variants_html(
        broken, _variant_plan(), []
    )
