"""The trials table of a run with its metrics, computed from the steps on read.

A run records what each trial measured (:data:`analysis.schema.TRIAL_COLUMNS`);
every metric of :data:`analysis.metrics.METRIC_COLUMNS` is computed here, one
participant at a time, by :func:`analysis.metrics.trial_metrics` from the step
columns it needs (:data:`analysis.metrics.METRIC_STEP_COLUMNS`). A run folder of
an older recorder that stored metrics (``effort``, ``reference_time_s``...) gets
them recomputed the same way; the stored values are ignored.

Effort is against the reference of the whole run: the participant's mean
successful No-Assist completion time of the task over all the No-Assist trials
that count (:func:`analysis.metrics.reference_times`). Only the last attempt of
each trial that ran counts (a skipped trial has no steps and no metrics).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.load.files import KEYS, CorruptFileError, read_parquet, to_pandas
from analysis.metrics import (
    DERIVED_COLUMNS,
    METRIC_COLUMNS,
    METRIC_STEP_COLUMNS,
    METRIC_TRIAL_COLUMNS,
    MetricsError,
    effort,
    reference_times,
    trial_metrics,
)
from analysis.schema import BASELINE, STEP_KEY, vector_columns

NEEDED_COLUMNS: tuple[str, ...] = (
    *KEYS,
    "phase",
    "task",
    "condition",
    *(c for c in METRIC_TRIAL_COLUMNS if c != "trial"),
    "duration_s",
)
"""Columns :func:`analysis.load.load` needs in ``trials.parquet`` (the others are kept)."""

STALE_COLUMNS: tuple[str, ...] = (*DERIVED_COLUMNS, "effort_online", "reference_time_s_online")
"""Derived columns an older run folder may hold: dropped on read, then recomputed."""

_COMPUTED = [c for c in METRIC_COLUMNS if c not in ("duration_s", "success")]
_STEP_READ = ["trial_id", *(c for c in METRIC_STEP_COLUMNS if c != STEP_KEY)]
_TRIAL_READ = [*METRIC_TRIAL_COLUMNS, *vector_columns("q_start", 7)]


def included(trials: pd.DataFrame) -> pd.Series:
    """True for the rows that count: not skipped, not practice, the last attempt of their trial."""
    keep = pd.Series(True, index=trials.index)
    if "outcome" in trials.columns:
        keep &= trials["outcome"].astype(str) != "skipped"
    if "practice" in trials.columns:
        keep &= ~trials["practice"].astype("boolean").fillna(False).astype(bool)
    if "attempt" in trials.columns and "trial" in trials.columns:
        attempt = pd.to_numeric(trials["attempt"]).fillna(0)
        last = attempt.groupby([trials["participant"], trials["phase"], trials["trial"]]).transform(
            "max"
        )
        keep &= attempt == last
    return keep


def participant_metrics(rows: pd.DataFrame, path: Path) -> pd.DataFrame:
    """The metrics of one participant's trials that have steps, on the index of ``rows``.

    Args:
        rows: The participant's rows of the trials table.
        path: The participant's step file.

    Returns:
        :data:`~analysis.metrics.METRIC_COLUMNS` (``effort`` NaN: it needs the
        run-wide reference) of every trial with steps.

    Raises:
        CorruptFileError: If the step file is unreadable, lacks a column, holds
            steps of a trial the trials table does not list, or bad steps.
    """
    steps = to_pandas(read_parquet(path, _STEP_READ))
    codes = pd.Index(rows["trial_id"].astype(str)).get_indexer(
        pd.Index(steps["trial_id"].astype(str))
    )
    if (codes < 0).any():
        unknown = sorted(set(steps["trial_id"].astype(str)[codes < 0]))
        raise CorruptFileError(path, f"holds steps of trials not in the trials table: {unknown}")
    if steps.empty:
        return pd.DataFrame(columns=list(METRIC_COLUMNS), dtype=float)
    steps = steps.drop(columns="trial_id").assign(**{STEP_KEY: codes})
    present = [c for c in _TRIAL_READ if c in rows.columns and c != STEP_KEY]
    trials = rows[present].assign(**{STEP_KEY: np.arange(len(rows))})
    try:
        table = trial_metrics(steps, trials)
    except MetricsError as exc:
        raise CorruptFileError(path, str(exc)) from exc
    table.index = rows.index[table.index.to_numpy()]
    return table


def _with_effort(out: pd.DataFrame) -> pd.DataFrame:
    """``reference_time_s`` and ``effort`` against the run-wide No-Assist reference."""
    reference = reference_times(out[out["included"]], baseline=BASELINE)
    out["reference_time_s"] = reference.reindex(out.index)
    if (~out["included"]).any():  # superseded attempts get their trial's reference too
        keys = out[["participant", "task"]].apply(tuple, axis=1)
        per_key = dict(zip(keys[out["included"]], reference, strict=True))
        out["reference_time_s"] = [per_key.get(k, float("nan")) for k in keys]
    out["effort"] = effort(
        out["input_time_s"].astype(float), out["reference_time_s"].astype(float)
    ).astype(float)
    ahead = [c for c in out.columns if c not in ("reference_time_s", *_COMPUTED)]
    return out[[*ahead, "reference_time_s", *_COMPUTED]]


def trial_table(trials: pd.DataFrame, step_files: Mapping[str, Path], path: Path) -> pd.DataFrame:
    """Every recorded trial with ``included`` and the metrics computed from the steps.

    Args:
        trials: ``trials.parquet`` as read.
        step_files: The step file of every participant of ``trials``.
        path: ``trials.parquet`` (named in errors).

    Returns:
        The recorded columns (stored metrics dropped; ``duration_s`` the steps'
        count times ``dt`` where the trial has steps), then ``included``,
        ``reference_time_s`` and the computed metrics.

    Raises:
        CorruptFileError: If a column is missing, a trial is listed twice or a step
            file is bad.
    """
    missing = [c for c in NEEDED_COLUMNS if c not in trials.columns]
    if missing:
        raise CorruptFileError(path, f"lacks columns {missing}")
    duplicated = trials.duplicated(list(KEYS))
    if duplicated.any():
        dup = trials.loc[duplicated, list(KEYS)].astype(str).agg("/".join, axis=1)
        raise CorruptFileError(path, f"lists trials more than once: {', '.join(dup)}")
    out = trials.drop(columns=[c for c in STALE_COLUMNS if c in trials.columns])
    out["included"] = included(out)
    for column in ("reference_time_s", *_COMPUTED):
        out[column] = pd.Series(np.nan, index=out.index, dtype=float)
    if out.empty:
        return out
    participant = out["participant"].astype(str)
    duration = out["duration_s"].astype(float)
    for name, file in step_files.items():
        table = participant_metrics(out[participant == name], file)
        for column in _COMPUTED:
            out.loc[table.index, column] = table[column].astype(float)
        duration.loc[table.index] = table["duration_s"].astype(float)
    out["duration_s"] = duration
    return _with_effort(out)
