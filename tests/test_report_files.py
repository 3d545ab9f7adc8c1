"""The report's files: readable modes, and the run's finish time shown."""

from __future__ import annotations

import json
import os
import stat
from datetime import UTC, datetime
from pathlib import Path

import pytest
from support.smoke_run import write_tiny_run

from analysis.load.files import FINISHED
from analysis.report import write_report
from study.run.finished import mark_finished


@pytest.fixture()
def owner_only_umask():
    old = os.umask(0o077)  # the strictest usual umask: mkstemp's 0600 would pass through it
    yield
    os.umask(old)


def test_index_and_stats_are_written_0644(tmp_path: Path, owner_only_umask) -> None:
    index = write_report(write_tiny_run(tmp_path / "run"))
    for path in (index, index.parent / "stats.json"):
        assert stat.S_IMODE(path.stat().st_mode) == 0o644, path


def test_a_run_without_a_finish_time_says_why(tmp_path: Path) -> None:
    page = write_report(write_tiny_run(tmp_path / "run")).read_text()
    assert "<th>finished</th><td>not recorded (the run stopped before its end" in page


def test_the_report_shows_the_recorded_finish_time_and_count(tmp_path: Path) -> None:
    run = write_tiny_run(tmp_path / "run")
    before = datetime.now(UTC).replace(microsecond=0)
    mark_finished(run, 14)
    data = json.loads((run / FINISHED).read_text())
    assert before <= datetime.fromisoformat(data["finished"]) <= datetime.now(UTC)
    page = write_report(run).read_text()
    assert f"<th>finished</th><td>{data['finished']} (14 trials recorded then)" in page


def test_a_finished_run_records_when_it_finished_and_how_many_trials(smoke_run: Path) -> None:
    data = json.loads((smoke_run / FINISHED).read_text())
    journal = (smoke_run / "journal.jsonl").read_text().splitlines()
    trials = sum(1 for line in journal if json.loads(line)["kind"] == "trial")
    assert data["trials"] == trials
    created = json.loads((smoke_run / "meta.json").read_text())["created"]
    assert datetime.fromisoformat(created) <= datetime.fromisoformat(data["finished"])
