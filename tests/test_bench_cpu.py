"""The CPU ledger of ``sari bench study`` observes a run without changing what it records."""

from __future__ import annotations

from argparse import Namespace
from pathlib import Path

import pandas as pd
import pytest
from support.runner_writer import TRAIN, tiny_protocol

from analysis.schema import WALL_COLUMNS
from study.bench.cpu import PARTS, CpuLedger
from study.bench.study import compare
from study.commands.bench import _profiles
from study.errors import UsageError
from study.run.learners import Model
from study.run.runner import run


def _trials(folder: Path) -> pd.DataFrame:
    return pd.read_parquet(folder / "trials.parquet").drop(
        columns=list(WALL_COLUMNS), errors="ignore"
    )


def test_a_run_under_the_ledger_records_the_same_trials_and_splits_its_time(
    tmp_path: Path,
) -> None:
    plain = run(tiny_protocol(1), tmp_path / "plain", train=TRAIN, progress=False)
    ledger = CpuLedger()
    fit = Model.fit
    with ledger.active():
        timed = run(tiny_protocol(1), tmp_path / "timed", train=TRAIN, progress=False)
    assert Model.fit is fit  # every wrapped call is restored
    pd.testing.assert_frame_equal(_trials(plain), _trials(timed))
    (row,) = ledger.per_participant()
    assert all(row[p] > 0 for p in (*PARTS, "physics"))
    assert row["physics"] < row["simulation"]
    assert abs(row["total"] - sum(row[p] for p in PARTS) - row["other"]) < 0.05


def test_the_comparison_flags_intervals_that_do_not_overlap() -> None:
    old = {
        "verdicts": {"H1": "not evaluable"},
        "effort": [
            {"phase": "a", "condition": "x", "mean": 0.5, "ci": [0.4, 0.6]},
            {"phase": "a", "condition": "y", "mean": 0.5, "ci": [0.4, 0.6]},
        ],
    }
    new = {
        "verdicts": {"H1": "not evaluable"},
        "effort": [
            {"phase": "a", "condition": "x", "mean": 0.55, "ci": [0.5, 0.65]},
            {"phase": "a", "condition": "y", "mean": 0.8, "ci": [0.7, 0.9]},
        ],
    }
    out = compare(old, new)
    assert out["verdicts_agree"] is True
    assert [c["overlap"] for c in out["effort"]] == [True, False]  # type: ignore[index]
    assert out["efforts_agree"] is False


def test_bench_study_takes_one_profile_and_bench_fit_two() -> None:
    assert _profiles(Namespace(profiles="fast"), 1) == ("fast",)
    assert _profiles(Namespace(profiles="paper, fast")) == ("paper", "fast")
    with pytest.raises(UsageError, match="two or more"):
        _profiles(Namespace(profiles="fast"))
    with pytest.raises(UsageError, match="different names"):
        _profiles(Namespace(profiles="fast,fast"), 1)
    with pytest.raises(UsageError, match="one or more"):
        _profiles(Namespace(profiles="quick"), 1)
