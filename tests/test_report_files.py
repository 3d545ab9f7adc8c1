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


def test_conditions_have_one_name_in_figures_and_tables_and_the_papers_once(
    tmp_path: Path,
) -> None:
    import re

    from analysis.figures import PAPER_NAMES, effort_figure, label
    from analysis.load import load

    run = load(write_tiny_run(tmp_path / "run"))
    fig = effort_figure(run)
    ticks = {t.get_text() for ax in fig.axes for t in ax.get_xticklabels()}
    assert ticks and ticks <= set(run.conditions)  # the protocol's names, as in the tables
    assert all(label(c) == c for c in run.conditions)
    page = write_report(tmp_path / "run").read_text()
    row = re.search(r"<th>conditions</th><td>([^<]*)</td>", page)
    assert row is not None
    for condition in run.conditions:  # the page escapes the apostrophe
        assert f"{condition} (the paper&#x27;s {PAPER_NAMES[condition]})" in row.group(1)


def test_exact_ties_are_counted_by_hand() -> None:
    import pandas as pd

    from analysis.report.ties import paired_ties

    rows = [
        # P1 known: sari and bayes both 0.5 (a tie), noassist 1.0
        ("P1", "known", "sari", 0.5),
        ("P1", "known", "bayes", 0.25),
        ("P1", "known", "bayes", 0.75),
        ("P1", "known", "noassist", 1.0),
        # P2 known: no ties
        ("P2", "known", "sari", 0.4),
        ("P2", "known", "bayes", 0.6),
        ("P2", "known", "noassist", 1.0),
        # P1 learn: sari = noassist
        ("P1", "learn", "sari", 0.9),
        ("P1", "learn", "noassist", 0.9),
    ]
    trials = pd.DataFrame(rows, columns=["participant", "phase", "condition", "effort"])
    # pairs: known 3 condition pairs x 2 participants = 6, learn 1 pair x 1 participant = 1
    assert paired_ties(trials) == (2, 7)


def test_the_report_explains_ties_with_the_probe_timer(smoke_run: Path, tmp_path: Path) -> None:
    from support.smoke_run import copy_run

    from analysis.load import load
    from analysis.report.ties import paired_ties

    run = copy_run(smoke_run, tmp_path / "run")
    ties, pairs = paired_ties(load(run).trials)
    page = write_report(run).read_text()
    if ties:
        assert f"{ties} of {pairs} paired means" in page and "probe_after" in page
    else:
        assert "Why paired efforts tie" not in page
