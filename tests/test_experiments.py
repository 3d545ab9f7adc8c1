"""The paper's simulations: the statistics that decide their claims, and the command that runs them.

Every claim needs ten evaluation seeds to be decided (``sari experiment NAME``
is the evidence); at test scale the statistics are checked on synthetic cases
whose truth is known, and one quick run checks what the table records.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from analysis.figures import experiment_figure, save
from assist.networks import auc as network_auc
from study.cli import main
from study.experiments.claims import against, all_of, auc, paired
from study.experiments.seeds import TUNING_SEEDS, evaluation_seeds
from study.experiments.suite import run_experiment

CLAIM_KEYS = {"holds", "estimate", "ci", "test", "p", "n"}


def test_a_real_paired_difference_holds_and_its_ci_excludes_the_null() -> None:
    rng = np.random.default_rng(0)
    b = rng.normal(1.0, 0.2, size=12)
    a = b - 0.3 + rng.normal(0.0, 0.05, size=12)  # truth: a is 0.3 below b
    claim = paired(a, b, "less")
    assert claim["holds"] and claim["ci"][1] < 0.0
    assert claim["ci"][0] < -0.3 < claim["ci"][1]
    expected = stats.ttest_rel(a, b, alternative="less").pvalue
    assert claim["p"] == pytest.approx(expected, rel=1e-9)
    assert set(claim) >= CLAIM_KEYS


def test_no_difference_does_not_hold_and_the_wrong_side_never_does() -> None:
    rng = np.random.default_rng(1)
    b = rng.normal(1.0, 0.2, size=12)
    same = paired(b + rng.normal(0.0, 0.1, size=12), b, "less")
    assert not same["holds"] and same["ci"][0] < 0.0 < same["ci"][1]
    worse = paired(b + 0.3, b, "less")
    assert not worse["holds"] and worse["p"] > 0.5


def test_non_inferiority_is_decided_against_the_margin() -> None:
    b = np.linspace(0.5, 1.0, 10)
    a = b + 0.02 + 0.01 * np.sin(np.arange(10))  # 0.02 worse, well inside a 0.1 margin
    assert paired(a, b, "less", margin=0.1)["holds"]
    assert not paired(a, b, "less")["holds"]
    assert against([0.7, 0.8, 0.75, 0.72, 0.78], "greater", 0.5)["holds"]


def test_every_part_must_hold_for_an_all_claim() -> None:
    yes = {"holds": True, "estimate": -1.0, "ci": [-2, -0.5], "p": 0.001, "n": 10}
    no = {"holds": False, "estimate": -0.1, "ci": [-0.3, 0.1], "p": 0.2, "n": 10}
    assert all_of({"a": yes, "b": yes})["holds"]
    combined = all_of({"a": yes, "b": no})
    assert not combined["holds"] and combined["p"] == 0.2


def test_one_seed_decides_nothing() -> None:
    claim = paired([0.1], [0.5], "less")
    assert not claim["holds"] and claim["p"] is None and claim["n"] == 1


def test_auc_agrees_with_the_rank_oracle() -> None:
    rng = np.random.default_rng(2)
    seen, unseen = rng.normal(1.0, 1.0, 200), rng.normal(0.0, 1.0, 300)
    assert auc(seen, unseen) == pytest.approx(network_auc(seen, unseen), abs=1e-12)
    assert auc(np.ones(5), np.zeros(5)) == 1.0


def test_evaluation_seeds_are_disjoint_from_tuning_seeds() -> None:
    assert len(evaluation_seeds(10)) == 10
    assert not set(evaluation_seeds(50)) & set(TUNING_SEEDS)


def test_the_experiment_command_writes_the_claims_the_seeds_and_a_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["experiment", "return", "--seeds", "1", "--workers", "1", "--quick", "--json"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((tmp_path / "return.json").read_text())
    assert printed["mean_beta"] == written["mean_beta"]
    assert written["evaluation_seeds"] == [1000] and written["seeds_disjoint"]
    assert written["tuning_seeds"] == list(TUNING_SEEDS)
    for claim in written["claims"].values():
        assert set(claim) >= CLAIM_KEYS
    assert all(isinstance(claim["holds"], bool) for claim in written["claims"].values())
    # both signals were calibrated to trust the same share of unseen steps
    for m in ("sari", "dropout"):
        assert written["unseen_trusted"][m] == pytest.approx(written["trust_share"], abs=0.02)
    assert (tmp_path / "return.png").stat().st_size > 10_000


def test_the_figures_draw_the_recognition_and_new_task_tables(tmp_path: Path) -> None:
    rec = {
        "experiment": "recognition",
        "final_error_m": {"sari": {"3": 0.01, "5": 0.008}, "dagger": {"3": 0.02, "5": 0.02}},
    }
    sweep = {m: {"0.05": 0.5, "0.3": 0.6} for m in ("sari", "noassist")}
    new = {
        "experiment": "new-tasks",
        "sigmas": [0.05, 0.3],
        "effort": {"fig9": {"seen": sweep}, "extension": {"new": sweep}},
        "success": {"fig9": {"seen": sweep}, "extension": {"new": sweep}},
    }
    for table in (rec, new):
        png = save(experiment_figure(table), tmp_path / f"{table['experiment']}.png")
        assert png.stat().st_size > 10_000


def test_tuning_uses_tuning_seeds_the_same_budget_and_keeps_the_best(tmp_path: Path) -> None:
    from study.errors import UsageError
    from study.experiments.tune import defaults, tune

    result = tune("bayes", trials=2, seeds=(0,), workers=1)
    assert [r["trial"] for r in result["log"]] == [0, 1]
    assert result["log"][0]["params"] == defaults("bayes")
    best = min(result["log"], key=lambda r: r["score"])
    assert result["chosen"] == best["params"] and result["tuning_seeds"] == [0]
    with pytest.raises(UsageError, match="tuning seeds must be among"):
        tune("bayes", trials=1, seeds=(1000,), workers=1)


def test_an_unknown_experiment_is_refused() -> None:
    from study.errors import UsageError

    with pytest.raises(UsageError, match="known: recognition, return, new-tasks"):
        run_experiment("fridge")
