"""Batch runs: backends and worker counts agree, kills lose nothing, failures stay contained,
phases run only after what they require, and session hooks start, skip, redo and stop."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd
import pytest
from support.killing import kill_when
from support.runner_writer import TRAIN, tiny_protocol  # noqa: E402
from support.whole_runs import IN_CI, measured_trials

from study.errors import UsageError
from study.protocol import Protocol
from study.run import (
    PhaseOrderError,
    RunFailed,
    SessionHooks,
    SessionStopped,
    TrialInfo,
    resume,
    run,
    run_participant,
)
from study.store import RunStore

WRITER = Path(__file__).resolve().parent / "support" / "runner_writer.py"


def _assert_same_run(a: Path, b: Path, participants: tuple[str, ...] = ("S01", "S02")) -> None:
    pd.testing.assert_frame_equal(measured_trials(a), measured_trials(b))
    for who in participants:
        pd.testing.assert_frame_equal(
            pd.read_parquet(a / "steps" / f"{who}.parquet"),
            pd.read_parquet(b / "steps" / f"{who}.parquet"),
        )
    pd.testing.assert_frame_equal(
        pd.read_parquet(a / "survey.parquet"), pd.read_parquet(b / "survey.parquet")
    )
    for who in participants:
        for model in sorted((a / "models" / who).glob("*.json")):
            assert (b / "models" / who / model.name).read_bytes() == model.read_bytes()


@pytest.fixture(scope="module")
def tiny() -> Protocol:
    return tiny_protocol()


@pytest.fixture(scope="module")
def reference(tiny: Protocol, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The uninterrupted run in this process, one participant after the other."""
    return run(tiny, tmp_path_factory.mktemp("ref") / "run", train=TRAIN, progress=False)


def test_two_processes_record_the_same_run_as_one(reference: Path, tmp_path: Path) -> None:
    folder = run(tiny_protocol(), tmp_path / "p2", workers=2, train=TRAIN, progress=False)
    _assert_same_run(reference, folder)


def test_ray_with_two_workers_records_the_same_run_as_one_process(
    reference: Path, tmp_path: Path
) -> None:
    if not IN_CI:
        pytest.importorskip("ray", reason="the ray extra is not installed")
    folder = run(
        tiny_protocol(), tmp_path / "r2", workers=2, backend="ray", train=TRAIN, progress=False
    )
    _assert_same_run(reference, folder)


def test_an_unknown_backend_is_refused_before_anything_is_written(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="unknown backend 'dask'.*process, ray"):
        run(tiny_protocol(), tmp_path / "x", backend="dask", train=TRAIN)
    assert not (tmp_path / "x").exists()


def _journaled_trials(folder: Path) -> list[tuple[str, str]]:
    journal = folder / "journal.jsonl"
    if not journal.is_file():
        return []
    out = []
    for line in journal.read_text().splitlines():
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line cut by the kill
        if entry.get("kind") == "trial":
            out.append((entry["participant"], entry["trial_id"]))
    return out


@pytest.mark.parametrize("kill_after", [1, 4, 7])
def test_a_parallel_run_killed_with_sigkill_resumes_to_the_uninterrupted_run(
    reference: Path, tmp_path: Path, kill_after: int
) -> None:
    folder = tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, str(WRITER), str(folder), "2"],
        start_new_session=True,  # its own process group: the kill takes the workers too
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    kill_when(proc, lambda: len(_journaled_trials(folder)) >= kill_after, timeout=120)
    before = _journaled_trials(folder)
    assert len(before) >= kill_after
    # every trial recorded before the kill is kept as it was, and none is run twice
    resume(folder, workers=2, progress=False)
    after = _journaled_trials(folder)
    assert after[: len(before)] == before
    assert len(after) == len(set(after)) == len(_journaled_trials(reference))
    _assert_same_run(reference, folder)


def _start_writer(folder: Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, str(WRITER), str(folder), "2"],
        start_new_session=True,  # its own process group: the kill takes the workers too
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def _kill_after(proc: subprocess.Popen[bytes], folder: Path, trials: int) -> None:
    kill_when(proc, lambda: len(_journaled_trials(folder)) >= trials, timeout=120)


def test_a_run_killed_twice_once_during_its_resume_ends_as_the_uninterrupted_run(
    reference: Path, tmp_path: Path
) -> None:
    folder = tmp_path / "killed"
    _kill_after(_start_writer(folder), folder, 2)
    first = _journaled_trials(folder)
    _kill_after(_start_writer(folder), folder, len(first) + 3)  # the writer resumes
    second = _journaled_trials(folder)
    assert second[: len(first)] == first
    resume(folder, workers=2, progress=False)
    after = _journaled_trials(folder)
    assert after[: len(second)] == second
    assert len(after) == len(set(after)) == len(_journaled_trials(reference))
    _assert_same_run(reference, folder)


UNGUARDED = """
import sys
sys.path.insert(0, {tests!r})
from support.runner_writer import TRAIN, tiny_protocol
from study.run import run

run(tiny_protocol(), {out!r}, workers=2, train=TRAIN, progress=False)
"""


def test_a_script_without_a_main_guard_gets_one_line_that_says_what_to_do(
    tmp_path: Path,
) -> None:
    script = tmp_path / "study_script.py"
    out = tmp_path / "run"
    script.write_text(UNGUARDED.format(tests=str(WRITER.parents[1]), out=str(out)))
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=300
    )
    assert done.returncode != 0
    advice = 'put the call under `if __name__ == "__main__":`'
    lines = [line for line in done.stderr.splitlines() if advice in line]
    # each spawned worker says it in one line, and the driver's failure repeats the advice
    assert any(line.startswith("sari: run() was called while a worker") for line in lines)
    assert "already holds a run" not in done.stderr


def test_a_participant_that_raises_is_reported_and_the_others_are_recorded(
    tiny: Protocol, tmp_path: Path
) -> None:
    """S02's recording holds a trial row the runner cannot rebuild (no start state)."""
    folder = tmp_path / "bad"
    for workers in (1, 2):
        target = folder / str(workers)
        meta = {
            "protocol": tiny.model_dump(mode="json"),
            "seed": tiny.seed,
            "participants": 2,
            "train": TRAIN,
        }
        from study.protocol import protocol_sha256

        store = RunStore.create(target, meta, protocol_sha256(tiny))
        row = {"task": "notepad", "phase": "known_demos", "success": 1.0, "duration_s": 1.0}
        store.record_trial("S02", "known_demos-000", 1, pd.DataFrame({"beta": [0.0]}), row)
        with pytest.raises(RunFailed, match=r"1 participant\(s\) failed(.|\n)*S02(.|\n)*q_start"):
            resume(target, workers=workers, progress=False)
        trials = measured_trials(target)
        s01 = trials[trials["participant"] == "S01"]
        assert len(s01) == 5 and s01["success"].notna().all()
        assert list(trials[trials["participant"] == "S02"]["trial_id"]) == ["known_demos-000"]


# ------------------------------------------------------------------ phase order


def test_a_phase_whose_prerequisite_did_not_run_is_refused(tmp_path: Path) -> None:
    with pytest.raises(PhaseOrderError, match="'learn'.*requires 'known_demos'"):
        run(tiny_protocol(), tmp_path / "a", phases=["learn"], train=TRAIN, progress=False)
    assert not (tmp_path / "a").exists()


def test_phases_can_run_on_different_days_in_order(reference: Path, tmp_path: Path) -> None:
    folder = run(tiny_protocol(), tmp_path / "b", phases=["known_demos"], train=TRAIN)
    assert set(measured_trials(folder)["phase"]) == {"known_demos"}
    assert len(pd.read_parquet(folder / "survey.parquet")) == 0  # the survey comes at the end
    resume(folder, phases=["learn"], progress=False)
    _assert_same_run(reference, folder)


class _Scripted(SessionHooks):
    """Answers the experimenter's prompts from a list: ("before", decision) / ("after", redo)."""

    def __init__(self, answers: Mapping[str, Any]) -> None:
        self.answers = dict(answers)
        self.seen: list[tuple[str, str]] = []

    def before(self, info: TrialInfo) -> Any:
        self.seen.append(("before", info.trial_id))
        return self.answers.get(f"before {info.trial_id}", "start")

    def after(self, info: TrialInfo, row: Mapping[str, Any]) -> bool:
        self.seen.append(("after", info.trial_id))
        return bool(self.answers.get(f"after {info.trial_id}", False))


def _store(protocol: Protocol, folder: Path) -> RunStore:
    from study.protocol import protocol_sha256

    meta = {"protocol": protocol.model_dump(mode="json"), "seed": 3, "participants": 1}
    return RunStore.create(folder, meta, protocol_sha256(protocol))


def test_skipping_every_trial_of_a_phase_refuses_the_phase_that_requires_it(
    tmp_path: Path,
) -> None:
    protocol = tiny_protocol(1)
    store = _store(protocol, tmp_path / "s")
    hooks = _Scripted({"before known_demos-000": "skip"})
    with pytest.raises(PhaseOrderError, match="'learn'.*'known_demos'.*all skipped"):
        run_participant(protocol, 0, store, 3, train=TRAIN, hooks=hooks)
    rows = store.trials()
    assert list(rows["outcome"]) == ["skipped"] and list(rows["trial_id"]) == ["known_demos-000"]


def test_a_redo_keeps_both_attempts_and_a_stop_resumes_where_it_stopped(tmp_path: Path) -> None:
    protocol = tiny_protocol(1)
    store = _store(protocol, tmp_path / "r")
    hooks = _Scripted({"after known_demos-000": True, "before learn-001": "stop"})
    with pytest.raises(SessionStopped, match="before learn-001"):
        run_participant(protocol, 0, store, 3, train=TRAIN, hooks=hooks)
    rows = store.trials()
    assert list(rows["trial_id"]) == ["known_demos-000", "known_demos-000-r1", "learn-000"]
    assert list(rows["attempt"]) == [0, 1, 0]
    assert rows["seed"].iloc[0] != rows["seed"].iloc[1]  # a redo runs from a seed of its own
    # another day: the recorded trials stand (no prompt for them), the rest runs
    again = _Scripted({})
    run_participant(protocol, 0, RunStore.open(tmp_path / "r"), 3, train=TRAIN, hooks=again)
    assert again.seen[0] == ("before", "learn-001")
    final = RunStore.open(tmp_path / "r").trials()
    assert list(final["trial_id"]) == [
        "known_demos-000",
        "known_demos-000-r1",
        "learn-000",
        "learn-001",
        "learn-002",
        "learn-003",
    ]
    # the model of learn-000 was fit on the redo only (one interaction), so round 0 exists once
    assert sorted(RunStore.open(tmp_path / "r").models()) == [("S01", r) for r in range(2)]


def test_copies_of_a_stopped_run_resume_identically(reference: Path, tmp_path: Path) -> None:
    """The journal cut after the first trial of S02, resumed on 2 processes."""
    copy = tmp_path / "cut"
    shutil.copytree(reference, copy)
    lines = (copy / "journal.jsonl").read_text().splitlines(keepends=True)
    first_s02 = next(i for i, x in enumerate(lines) if '"participant":"S02"' in x)
    (copy / "journal.jsonl").write_text("".join(lines[: first_s02 + 1]))
    resume(copy, workers=2, progress=False)
    _assert_same_run(reference, copy)
