"""The session's survey with the experience responder: recorded, flagged, resumable."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from study.protocol import load_protocol, with_overrides
from study.run.runner import resume, run
from study.run.seeds import SURVEY_TAG, rng_of
from study.run.stored_trials import recorded_of
from study.store import RunStore
from study.trial.survey import experience_row, recorded_metrics, synthetic_answers


@pytest.fixture(scope="module")
def tiny():
    """A demo of the notepad, then one Bayes trial on it: no training, one helped trial."""
    base = load_protocol("protocols/smoke.yaml")
    phases = [p.model_dump() for p in base.phases]
    demos = {**phases[0], "tasks": ["notepad"]}
    known = {**phases[1], "tasks": ["notepad"], "conditions": ["bayes"]}  # knows notepad, tape
    return with_overrides(
        base,
        phases=[demos, known],
        analysis=None,
        **{"participants.simulated.count": 1, "survey.responder.model": "experience"},
    )


@pytest.fixture(scope="module")
def whole(tiny, tmp_path_factory) -> Path:
    return run(tiny, tmp_path_factory.mktemp("survey") / "whole")


def _survey(folder: Path) -> pd.DataFrame:
    return RunStore.open(folder).survey().sort_values("item").reset_index(drop=True)


def test_the_answers_follow_the_recorded_trials_and_are_flagged(tiny, whole: Path) -> None:
    store = RunStore.open(whole)
    recorded = recorded_of(store, "S01")
    phases = [p.name for p in tiny.phases]
    rows = [
        experience_row(
            phases.index(row["phase"]),
            row,
            recorded_metrics(row, recorded.steps[tid]),
            int(row["model_round"]),
        )
        for tid, row in recorded.rows.items()
    ]
    assert [r["condition"] for r in rows] == ["noassist", "bayes"]
    survey = tiny.survey
    expected = synthetic_answers(
        survey.scales,
        survey.low,
        survey.high,
        survey.responder.config(),
        rows,
        rng_of(tiny.seed, 0, SURVEY_TAG),
    )
    unfelt = synthetic_answers(
        survey.scales,
        survey.low,
        survey.high,
        survey.responder.config(),
        [],
        rng_of(tiny.seed, 0, SURVEY_TAG),
    )
    assert expected["value"].tolist() != unfelt["value"].tolist()  # the trials moved answers
    answers = _survey(whole)
    assert answers["synthetic"].all()
    assert answers["value"].tolist() == expected.sort_values("item")["value"].tolist()


def test_a_resumed_participant_answers_as_an_uninterrupted_one(tiny, whole, tmp_path) -> None:
    folder = run(tiny, tmp_path / "parts", phases=["known_demos"])
    assert RunStore.open(folder).survey().empty  # the last phase did not run
    resume(folder)
    pd.testing.assert_frame_equal(_survey(folder), _survey(whole))
