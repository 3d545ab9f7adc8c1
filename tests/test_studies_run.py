"""Studies of studies that run: the nesting claim, kill and resume, and Ray against processes.

The tiny protocol (tests/support/studies_writer.py) has three trials per
participant and short training; its plan runs 2 studies of 4 participants,
analysed at n = 3 and 4.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from support.killing import kill_when
from support.studies_writer import TRAIN, tiny_plan, tiny_studies_protocol
from support.whole_runs import IN_CI, measured_trials

from analysis.power import verdict_table
from study.protocol import with_overrides
from study.run.runner import run
from study.studies import (
    JOURNAL,
    ResultsJournal,
    analyse,
    execute,
    study_folder,
    study_seed,
)

WRITER = Path(__file__).resolve().parent / "support" / "studies_writer.py"


def _table(records: list[dict]) -> pd.DataFrame:
    return verdict_table(sorted(records, key=lambda r: (r["point"], r["study"], r["n"])))


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[dict]]:
    """The uninterrupted power study, in this process."""
    out = tmp_path_factory.mktemp("power") / "ref"
    return out, execute(tiny_plan(), out, progress=False)


def test_every_study_is_journaled_once_at_every_n(reference) -> None:
    out, records = reference
    keys = [(r["point"], r["study"], r["n"]) for r in records]
    assert sorted(keys) == [(0, k, n) for k in range(2) for n in (3, 4)]
    assert [r["seed"] for r in records if r["n"] == 3] == [study_seed(5, 0), study_seed(5, 1)]
    assert {v for r in records for v in r["verdicts"].values()} <= {
        "supported",
        "not supported",
        "not evaluable",
        "not evidence",
    }
    assert all(r["verdicts"]["Likert"] == "not evidence" for r in records)


def test_the_first_n_participants_of_a_study_are_a_study_of_n(reference, tmp_path) -> None:
    out, records = reference
    nested = study_folder(out, 0, 0)
    small = with_overrides(tiny_studies_protocol(), **{"participants.simulated.count": 3})
    alone = run(small, tmp_path / "n3", seed=study_seed(5, 0), train=TRAIN, progress=False)
    first = measured_trials(nested)
    pd.testing.assert_frame_equal(
        first[first["participant"].isin(["S01", "S02", "S03"])].reset_index(drop=True),
        measured_trials(alone),
    )
    for who in ("S01", "S02", "S03"):
        pd.testing.assert_frame_equal(
            pd.read_parquet(nested / "steps" / f"{who}.parquet"),
            pd.read_parquet(alone / "steps" / f"{who}.parquet"),
        )
    journaled = next(r for r in records if (r["study"], r["n"]) == (0, 3))
    assert analyse(alone, small, (3,))[0]["verdicts"] == journaled["verdicts"]


def _lines(path: Path) -> int:
    return path.read_bytes().count(b"\n") if path.is_file() else 0


def test_a_power_study_killed_mid_study_resumes_to_the_same_table(reference, tmp_path) -> None:
    _, records = reference
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, str(WRITER), str(out)],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    second = study_folder(out, 0, 1) / "journal.jsonl"
    # kill once study 0 is journaled and study 1 has recorded a few trials
    kill_when(
        proc, lambda: _lines(out / JOURNAL) >= 2 and _lines(second) >= 2, timeout=300, poll=0.01
    )
    before = ResultsJournal(out).records
    assert {r["study"] for r in before} == {0}
    resumed = execute(tiny_plan(), out, progress=False, drop=True)
    assert resumed[: len(before)] == before
    keys = [(r["point"], r["study"], r["n"]) for r in resumed]
    assert len(keys) == len(set(keys)) == len(records)
    pd.testing.assert_frame_equal(_table(resumed), _table(records))
    assert not any((out / "runs" / "p000").iterdir())  # --drop-recordings
    assert execute(tiny_plan(), out, progress=False) == resumed  # done: nothing runs


def test_ray_tasks_give_the_same_table_as_the_process_backend(reference, tmp_path) -> None:
    if not IN_CI:
        pytest.importorskip("ray", reason="the ray extra is not installed")
    _, records = reference
    on_ray = execute(tiny_plan(), tmp_path / "ray", backend="ray", workers=2, progress=False)
    pd.testing.assert_frame_equal(_table(on_ray), _table(records))
    assert sorted(on_ray, key=lambda r: (r["study"], r["n"])) == sorted(
        records, key=lambda r: (r["study"], r["n"])
    )
