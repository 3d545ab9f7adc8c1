"""Opening a run folder (:func:`load`) and an experiment's table (:func:`load_experiment`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from analysis.layout import PARTS
from analysis.load.files import (
    META,
    STEPS,
    SURVEY,
    TRIALS,
    CorruptFileError,
    MissingFileError,
    check_footer,
    read_json,
    read_meta,
    read_parquet,
    read_survey,
    to_pandas,
)
from analysis.load.metrics_on_read import trial_table
from analysis.load.run import Run, unique_values


def load(run_dir: str | Path, *, steps: bool = False) -> Run:
    """Load a run folder.

    Reads ``meta.json``, ``trials.parquet`` and ``survey.parquet``, and from every
    participant's step file the columns the metrics need (the trials' metrics are
    computed on read, see :mod:`analysis.load.metrics_on_read`); the whole step
    tables are read on first use of :attr:`Run.steps`.

    Args:
        run_dir: The run folder.
        steps: Read the steps now rather than on first use.

    Returns:
        The run.

    Raises:
        MissingFileError: If ``meta.json``, ``trials.parquet`` or a participant's
            step file is missing.
        CorruptFileError: If a file is unreadable (truncated parquet, bad JSON) or
            lacks a required column.
    """
    folder = Path(run_dir)
    if not folder.is_dir():
        raise MissingFileError(folder, "no such run folder")
    meta = read_meta(folder / META)
    trials_path = folder / TRIALS
    if not trials_path.is_file():
        hint = " (the run did not finish: `sari resume` completes it)"
        raise MissingFileError(trials_path, "missing" + (hint if (folder / PARTS).is_dir() else ""))
    recorded = to_pandas(read_parquet(trials_path))
    survey = read_survey(folder / SURVEY)
    step_files: dict[str, Path] = {}
    if "participant" in recorded.columns:
        for participant in sorted(unique_values(recorded["participant"])):
            path = folder / STEPS / f"{participant}.parquet"
            check_footer(path)
            step_files[participant] = path
    trials = trial_table(recorded, step_files, trials_path)
    counted = trials[trials["included"]].reset_index(drop=True)
    run = Run(
        folder=folder,
        meta=meta,
        trials=counted,
        survey=survey,
        step_files=step_files,
        all_trials=trials,
    )
    if steps:
        _ = run.steps
    return run


def load_experiment(json_path: str | Path) -> dict[str, Any]:
    """Load the table of a simulation experiment (E1-E3) written by ``sari experiment``.

    Args:
        json_path: The experiment's JSON file.

    Returns:
        The table, ready for :func:`analysis.figures.experiment_figure`.

    Raises:
        MissingFileError: If the file is missing.
        CorruptFileError: If it is not a JSON object naming its ``experiment``.
    """
    path = Path(json_path)
    if not path.is_file():
        raise MissingFileError(path, "missing")
    table = read_json(path)
    if not isinstance(table, dict) or "experiment" not in table:
        raise CorruptFileError(path, "expected a JSON object with an 'experiment' key")
    return table
