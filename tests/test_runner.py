"""The study runner: complete, deterministic, resumable runs."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from study.protocol import load_protocol, with_overrides
from study.run.runner import resume, run
from study.store import RunStore

TRAIN = {"sari": {"steps": 20, "disc_steps": 5, "warm_steps": 5}}


@pytest.fixture(scope="module")
def tiny():
    """smoke.yaml cut down: demos of one known task, then one new task with retraining."""
    base = load_protocol("protocols/smoke.yaml")
    phases = [p.model_dump() for p in base.phases]
    demos = {**phases[0], "tasks": ["notepad"]}
    learn = {**phases[2], "tasks": ["cup"], "requires": ["known_demos"], "retrain_every": 1}
    # the smoke plan names phases this cut-down protocol lacks: no registered plan
    return with_overrides(
        base, phases=[demos, learn], analysis=None, **{"participants.simulated.count": 1}
    )


def _tables(folder: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    trials = pd.read_parquet(folder / "trials.parquet")
    steps = pd.read_parquet(folder / "steps" / "S01.parquet")
    wall = [c for c in trials.columns if c.startswith("wall_")]
    return trials.drop(columns=wall), steps


@pytest.fixture(scope="module")
def first(tiny, tmp_path_factory) -> Path:
    return run(tiny, tmp_path_factory.mktemp("runs") / "a", train=TRAIN)


def test_full_run_records_every_trial_and_round(first: Path) -> None:
    store = RunStore.open(first)
    trials = store.trials()
    # demos: 1 noassist trial; learn: sari x2 then noassist x2 on cup
    assert list(trials["trial_id"]) == [
        "known_demos-000",
        "learn-000",
        "learn-001",
        "learn-002",
        "learn-003",
    ]
    assert list(trials["condition"]) == ["noassist", "sari", "sari", "noassist", "noassist"]
    # fit before the first sari trial (on the demo), refit after it
    assert sorted(store.models()) == [("S01", 0), ("S01", 1)]
    assert list(trials["model_round"]) == [-1, 0, 1, -1, -1]
    assert (first / "steps" / "S01.parquet").is_file()
    survey = store.survey()
    assert len(survey) == 5 and survey["synthetic"].all()
    assert survey["value"].between(1, 7).all()


def test_same_seed_same_data(tiny, first: Path, tmp_path: Path) -> None:
    again = run(tiny, tmp_path / "b", train=TRAIN)
    a, b = _tables(first), _tables(again)
    pd.testing.assert_frame_equal(a[0], b[0])
    pd.testing.assert_frame_equal(a[1], b[1])


def test_resume_after_losing_the_last_trial(first: Path, tmp_path: Path) -> None:
    import shutil

    copy = tmp_path / "c"
    shutil.copytree(first, copy)
    journal = copy / "journal.jsonl"
    lines = journal.read_text().splitlines(keepends=True)
    last = max(i for i, line in enumerate(lines) if '"kind":"trial"' in line)
    kept = [line for i, line in enumerate(lines) if i < last]  # the last trial and later
    journal.write_text("".join(kept))
    for name in ("trials.parquet", "survey.parquet"):
        (copy / name).unlink()
    resume(copy)
    a, b = _tables(first), _tables(copy)
    pd.testing.assert_frame_equal(a[0], b[0])
    pd.testing.assert_frame_equal(a[1], b[1])


def test_resume_after_losing_a_model_round(first: Path, tmp_path: Path) -> None:
    """Cut the journal after round 0: the model is refit, the data is equal."""
    import shutil

    copy = tmp_path / "d"
    shutil.copytree(first, copy)
    journal = copy / "journal.jsonl"
    lines = journal.read_text().splitlines(keepends=True)
    cut = next(i for i, line in enumerate(lines) if '"kind":"model"' in line)
    journal.write_text("".join(lines[: cut + 2]))  # round 0 and the trial it ran
    resume(copy)
    a, b = _tables(first), _tables(copy)
    pd.testing.assert_frame_equal(a[0], b[0])
    pd.testing.assert_frame_equal(a[1], b[1])
    assert sorted(RunStore.open(copy).models()) == [("S01", 0), ("S01", 1)]


def test_two_workers_equal_one(tiny, tmp_path: Path) -> None:
    two = with_overrides(tiny, **{"participants.simulated.count": 2})
    one_folder = run(two, tmp_path / "one", train=TRAIN)
    par_folder = run(two, tmp_path / "par", workers=2, train=TRAIN)
    a = pd.read_parquet(one_folder / "trials.parquet").drop(columns=["wall_duration_s"])
    b = pd.read_parquet(par_folder / "trials.parquet").drop(columns=["wall_duration_s"])
    pd.testing.assert_frame_equal(a, b)
    for who in ("S01", "S02"):
        pd.testing.assert_frame_equal(
            pd.read_parquet(one_folder / "steps" / f"{who}.parquet"),
            pd.read_parquet(par_folder / "steps" / f"{who}.parquet"),
        )
