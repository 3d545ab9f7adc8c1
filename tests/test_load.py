from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from support.smoke_run import TINY_EFFORT, copy_run, write_tiny_run

from analysis.errors import AnalysisError
from analysis.load import (
    SURVEY_COLUMNS,
    CorruptFileError,
    MissingFileError,
    Run,
    RunFolderError,
    load,
    load_experiment,
)
from analysis.metrics import METRIC_COLUMNS, METRIC_STEP_COLUMNS, trial_metrics


@pytest.fixture()
def tiny(tmp_path: Path) -> Path:
    return write_tiny_run(tmp_path / "tiny")


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


# ---------------------------------------------------------------- effort


def test_effort_is_computed_against_every_successful_noassist_trial(tiny: Path) -> None:
    run = load(tiny)
    np.testing.assert_allclose(run.trials["effort"], TINY_EFFORT, rtol=1e-12, equal_nan=True)
    assert "effort_online" not in run.trials.columns
    assert set(METRIC_COLUMNS) <= set(run.trials.columns)


def test_stored_metrics_of_an_older_run_folder_are_ignored(tiny: Path, tmp_path: Path) -> None:
    old = load(write_tiny_run(tmp_path / "old", stored_metrics=True))
    assert pd.read_parquet(old.folder / "trials.parquet")["effort"].isna().all()
    new = load(tiny)
    pd.testing.assert_frame_equal(old.trials, new.trials)
    pd.testing.assert_frame_equal(old.all_trials, new.all_trials)


def test_the_metrics_are_those_of_trial_metrics_on_each_trial(smoke_run: Path) -> None:
    run = load(smoke_run)
    steps = run.step_table(list(METRIC_STEP_COLUMNS))
    for _, row in run.trials.sample(8, random_state=0).iterrows():
        mine = steps[
            (steps["participant"] == row["participant"]) & (steps["trial_id"] == row["trial_id"])
        ]
        one = trial_metrics(
            mine.drop(columns=["participant", "trial_id"]).assign(trial=0),
            pd.DataFrame([row]).assign(trial=0),
            reference_time_s=row["reference_time_s"],
        ).iloc[0]
        for column in METRIC_COLUMNS:
            assert one[column] == row[column] or (pd.isna(one[column]) and pd.isna(row[column]))


def test_reference_is_the_mean_successful_noassist_duration(tiny: Path) -> None:
    trials = load(tiny).trials.set_index(["participant", "task"])["reference_time_s"]
    assert trials.loc[("P1", "notepad")].unique().tolist() == [8.0]
    assert trials.loc[("P1", "cup")].unique().tolist() == [4.0]
    assert trials.loc[("P2", "notepad")].unique().tolist() == [4.0]
    assert trials.loc[("P2", "cup")].isna().all()


def test_effort_of_the_smoke_run_is_input_time_over_reference(smoke_run: Path) -> None:
    trials = load(smoke_run).trials
    expected = trials["input_time_s"] / trials["reference_time_s"]
    np.testing.assert_allclose(trials["effort"], expected, rtol=1e-12, equal_nan=True)


# ---------------------------------------------------------------- the Run


def test_a_run_lists_its_participants_phases_conditions_and_tasks(smoke_run: Path) -> None:
    run = load(smoke_run)
    assert isinstance(run, Run)
    assert run.participants == ("S01", "S02")
    assert run.phases == ("known_demos", "known", "learn", "revisit")
    assert set(run.conditions) == {"noassist", "bayes", "sari", "sari_task", "sari_all"}
    assert set(run.tasks) == {"notepad", "tape", "cup", "drawer"}
    assert run.seed == 1
    assert run.protocol["study"] == "smoke"
    assert run.phase("learn")["retrain_every"] == 2
    assert run.synthetic_survey


def test_steps_are_read_on_first_use_and_match_the_trials(smoke_run: Path) -> None:
    run = load(smoke_run)
    assert "steps" not in run.__dict__
    steps = run.steps
    assert run.steps is steps  # cached
    keys = set(map(tuple, steps[["participant", "trial_id"]].drop_duplicates().to_numpy()))
    assert keys == set(map(tuple, run.trials[["participant", "trial_id"]].to_numpy()))
    assert {"beta", "ee_x", "ee_y", "t", "q_6", "a_safe_6"} <= set(steps.columns)


def test_a_column_subset_of_the_steps_reads_only_those_and_the_keys(smoke_run: Path) -> None:
    run = load(smoke_run)
    table = run.step_table(["t", "beta"])
    assert list(table.columns) == ["participant", "trial_id", "t", "beta"]
    assert len(table) == len(run.steps)
    one = run.steps_of("S02", columns=["beta"])
    assert set(one["participant"]) == {"S02"}
    with pytest.raises(RunFolderError, match="no participant 'S09'.*known: S01, S02"):
        run.steps_of("S09")


def test_steps_can_be_read_at_load_time(tiny: Path) -> None:
    run = load(tiny, steps=True)
    assert "steps" in run.__dict__
    assert len(run.steps) > 0


def test_extra_columns_are_kept(tiny: Path) -> None:
    assert (load(tiny).trials["attempt"] == 1).all()


def test_a_run_without_survey_has_an_empty_survey_table(tmp_path: Path) -> None:
    run = load(write_tiny_run(tmp_path / "tiny", survey=False))
    assert run.survey.empty
    assert tuple(run.survey.columns) == SURVEY_COLUMNS
    assert not run.synthetic_survey


def test_loading_reads_the_metric_columns_once_and_the_whole_steps_once_on_first_use(
    smoke_run: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """What keeps loading fast: no step file read twice, the full tables only when asked."""
    import analysis.load.metrics_on_read as on_read
    import analysis.load.run as run_module

    reads: list[tuple[str, tuple[str, ...] | None]] = []

    def counting(read):  # type: ignore[no-untyped-def]
        def wrapper(path, columns=None):  # type: ignore[no-untyped-def]
            reads.append((Path(path).parent.name, None if columns is None else tuple(columns)))
            return read(path, columns)

        return wrapper

    monkeypatch.setattr(on_read, "read_parquet", counting(on_read.read_parquet))
    monkeypatch.setattr(run_module, "read_parquet", counting(run_module.read_parquet))
    run = load(smoke_run)
    on_load = [r for r in reads if r[0] == "steps"]
    assert len(on_load) == len(run.participants) >= 2  # one read per participant
    needed = {"participant", "trial_id", *METRIC_STEP_COLUMNS}
    assert all(cols is not None and set(cols) <= needed for _, cols in on_load)
    assert "steps" not in vars(run)  # the whole step tables wait for first use
    reads.clear()
    first = run.steps
    assert reads == [("steps", None)] * len(run.participants)
    reads.clear()
    assert run.steps is first and reads == []  # kept


# ---------------------------------------------------------------- errors name the file


def test_a_missing_folder_is_named(tmp_path: Path) -> None:
    with pytest.raises(MissingFileError, match="nowhere: no such run folder"):
        load(tmp_path / "nowhere")


@pytest.mark.parametrize("name", ["meta.json", "trials.parquet"])
def test_a_missing_file_is_named(tiny: Path, name: str) -> None:
    (tiny / name).unlink()
    with pytest.raises(MissingFileError, match=rf"{name}: missing") as info:
        load(tiny)
    assert info.value.path == tiny / name
    assert isinstance(info.value, AnalysisError)


def test_a_missing_steps_file_is_named(tiny: Path) -> None:
    (tiny / "steps" / "P2.parquet").unlink()
    with pytest.raises(MissingFileError, match=r"steps/P2\.parquet: missing"):
        load(tiny)


@pytest.mark.parametrize(
    "name", ["trials.parquet", "survey.parquet", "steps/P1.parquet", "steps/P2.parquet"]
)
def test_a_truncated_parquet_file_is_named(tiny: Path, name: str) -> None:
    _truncate(tiny / name)
    with pytest.raises(CorruptFileError, match=rf"{name}: not a readable parquet file"):
        load(tiny)


def test_a_steps_file_truncated_after_loading_is_named_on_first_use(tiny: Path) -> None:
    run = load(tiny)
    _truncate(tiny / "steps" / "P1.parquet")
    with pytest.raises(CorruptFileError, match=r"steps/P1\.parquet"):
        _ = run.steps


def test_corrupt_meta_is_named(tiny: Path) -> None:
    (tiny / "meta.json").write_text('{"seed": 1,')
    with pytest.raises(CorruptFileError, match=r"meta\.json: not valid JSON"):
        load(tiny)


def test_a_trials_table_without_a_needed_column_is_named(tiny: Path) -> None:
    trials = pd.read_parquet(tiny / "trials.parquet").drop(columns=["dt"])
    trials.to_parquet(tiny / "trials.parquet", index=False)
    with pytest.raises(CorruptFileError, match=r"trials\.parquet: lacks columns \['dt'\]"):
        load(tiny)


def test_steps_of_an_unknown_trial_are_named(tiny: Path) -> None:
    path = tiny / "steps" / "P1.parquet"
    steps = pd.read_parquet(path)
    steps.loc[steps.index[:3], "trial_id"] = "nowhere-000"
    steps.to_parquet(path, index=False)
    with pytest.raises(CorruptFileError, match=r"P1\.parquet: holds steps of trials not in"):
        load(tiny)


def test_an_unfinished_run_says_how_to_finish_it(smoke_run: Path, tmp_path: Path) -> None:
    run = copy_run(smoke_run, tmp_path / "run")
    (run / "trials.parquet").unlink()
    (run / "parts").mkdir()
    with pytest.raises(MissingFileError, match="sari resume"):
        load(run)


# ---------------------------------------------------------------- experiments


def test_an_experiment_table_loads_and_a_bad_one_is_named(tmp_path: Path) -> None:
    good = tmp_path / "recognition.json"
    good.write_text(json.dumps({"experiment": "recognition", "final_error_m": {}}))
    assert load_experiment(good)["experiment"] == "recognition"
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2]")
    with pytest.raises(CorruptFileError, match=r"bad\.json: expected a JSON object"):
        load_experiment(bad)
    with pytest.raises(MissingFileError, match=r"none\.json: missing"):
        load_experiment(tmp_path / "none.json")


def test_only_the_last_attempt_of_a_trial_and_no_skipped_trial_counts(tiny: Path) -> None:
    """A real session's redo and skip: the superseded noassist attempt leaves the reference."""
    path = tiny / "trials.parquet"
    trials = pd.read_parquet(path)
    trials["outcome"] = np.where(trials["success"] > 0, "success", "timeout")
    first = trials.iloc[[2]].assign(trial_id="known-002-r0", duration_s=60.0, attempt=0)
    redo = trials.index[2]
    trials.loc[redo, "trial_id"] = "known-002-r1"
    steps_path = tiny / "steps" / "P1.parquet"
    steps = pd.read_parquet(steps_path)
    steps["trial_id"] = steps["trial_id"].replace("known-002", "known-002-r1")
    steps.to_parquet(steps_path, index=False)
    skipped = trials.iloc[[5]].assign(
        trial_id="learn-009", trial=9, outcome="skipped", success=np.nan, duration_s=0.0
    )
    pd.concat([trials, first, skipped], ignore_index=True).to_parquet(path, index=False)
    run = load(tiny)
    assert len(run.all_trials) == len(trials) + 2
    assert list(run.all_trials["included"]).count(False) == 2
    assert "known-002-r0" not in set(run.trials["trial_id"])
    assert "learn-009" not in set(run.trials["trial_id"])
    # the 60 s first attempt does not enter P1's notepad reference (still (6 + 10) / 2)
    reference = run.trials.set_index(["participant", "task"])["reference_time_s"]
    assert reference.loc[("P1", "notepad")].unique().tolist() == [8.0]
    np.testing.assert_allclose(run.trials["effort"], TINY_EFFORT, rtol=1e-12, equal_nan=True)
