"""The tables the hypotheses test: participant means per phase and condition."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from analysis.hypotheses.spec import HypothesisError, MissingData, NotEvaluable

TRIAL_NEEDS: tuple[str, ...] = ("participant", "phase", "condition", "repetition")
"""Columns of the trials table the hypotheses need (besides the dependent variable)."""


def check_trials(trials: pd.DataFrame, dv: str) -> pd.DataFrame:
    """A copy of ``trials`` with string participants and a numeric ``dv``.

    Raises:
        HypothesisError: If a needed column is missing.
    """
    missing = [c for c in (*TRIAL_NEEDS, dv) if c not in trials.columns]
    if missing:
        raise HypothesisError(
            f"trials table: missing column(s) {', '.join(missing)} "
            f"(columns: {', '.join(map(str, trials.columns))})"
        )
    out = trials.copy()
    out["participant"] = out["participant"].astype(str)
    out[dv] = pd.to_numeric(out[dv], errors="coerce").astype(float)
    values = out[dv].to_numpy()
    bad = np.isinf(values) | (values < 0)
    if bad.any():
        first = out[bad].iloc[0]
        raise HypothesisError(
            f"trials table: {int(bad.sum())} trial(s) with a negative or infinite {dv} "
            f"(first: participant {first['participant']}, phase {first['phase']}, "
            f"condition {first['condition']}, {dv} = {first[dv]}); {dv} is a share of time "
            "or a duration, never below 0: the recording or its metric is wrong"
        )
    return out


def effort_table(trials: pd.DataFrame) -> pd.DataFrame:
    """Effort per phase and condition, over participant means (a table for the report).

    Args:
        trials: The trials table (columns ``participant, phase, condition, effort``;
            ``success`` optional).

    Returns:
        One row per (phase, condition) in order of appearance, columns ``phase,
        condition, n`` (participants with an effort), ``n_trials, n_missing`` (trials
        without an effort), ``mean, sd, median`` (of the participant means) and
        ``success_rate`` (over the trials; NaN without a ``success`` column).

    Raises:
        HypothesisError: If a column is missing.
    """
    missing = [c for c in ("participant", "phase", "condition", "effort") if c not in trials]
    if missing:
        raise HypothesisError(f"effort_table: missing column(s) {', '.join(missing)}")
    data = trials.assign(effort=pd.to_numeric(trials["effort"], errors="coerce").astype(float))
    rows = []
    for (phase, condition), group in data.groupby(["phase", "condition"], sort=False):
        means = group.groupby("participant", sort=False)["effort"].mean().dropna()
        success = (
            float(pd.to_numeric(group["success"], errors="coerce").mean())
            if "success" in group
            else math.nan
        )
        rows.append(
            {
                "phase": str(phase),
                "condition": str(condition),
                "n": len(means),
                "n_trials": len(group),
                "n_missing": int(group["effort"].isna().sum()),
                "mean": float(means.mean()) if len(means) else math.nan,
                "sd": float(means.std(ddof=1)) if len(means) > 1 else math.nan,
                "median": float(means.median()) if len(means) else math.nan,
                "success_rate": success,
            }
        )
    columns = ["phase", "condition", "n", "n_trials", "n_missing", "mean", "sd", "median"]
    return pd.DataFrame(rows, columns=[*columns, "success_rate"])


def rows_of(trials: pd.DataFrame, phase: str, condition: str, dv: str) -> pd.DataFrame:
    """The trials of (phase, condition).

    Raises:
        MissingData: If the run has no such phase, condition or values of ``dv``.
    """
    in_phase = trials[trials["phase"] == phase]
    if in_phase.empty:
        known = ", ".join(map(str, pd.unique(trials["phase"]))) or "none"
        raise MissingData(f"no phase {phase!r} in this run (phases: {known})")
    rows = in_phase[in_phase["condition"] == condition]
    if rows.empty:
        known = ", ".join(map(str, pd.unique(in_phase["condition"])))
        raise MissingData(f"no condition {condition!r} in phase {phase!r} (conditions: {known})")
    if rows[dv].isna().all():
        raise MissingData(f"no {dv} recorded for {condition!r} in phase {phase!r}")
    return rows


def means(
    trials: pd.DataFrame, phase: str, condition: str, dv: str, planned: int | None = None
) -> pd.Series:
    """Participant means of ``dv`` over the trials of (phase, condition).

    Args:
        trials: The trials that count.
        phase: The phase.
        condition: The condition.
        dv: The dependent variable.
        planned: Kept trials with a value each participant needs in the cell (None:
            any number); a participant with fewer gets NaN (incomplete).
    """
    return planned_means(rows_of(trials, phase, condition, dv), dv, planned)


def planned_means(rows: pd.DataFrame, dv: str, planned: int | None) -> pd.Series:
    """Participant means of ``dv`` in ``rows``, NaN for fewer than ``planned`` values."""
    grouped = rows.groupby("participant")[dv]
    out = grouped.mean()
    if planned is not None:
        out = out.where(grouped.count() >= planned)
    return out


def of_planned(n_complete: int, everyone: list[str], planned: int | None) -> str:
    """``"8 complete of 10 planned participants (8 recorded)"``, or of the recorded ones."""
    if planned is None:
        return f"{n_complete} complete of {len(everyone)} participants"
    recorded = "" if len(everyone) == planned else f", {len(everyone)} recorded"
    return f"{n_complete} complete of {planned} planned participants{recorded}"


def pair(s1: pd.Series, s2: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    """Two participant series aligned on the union of participants (NaN where absent)."""
    index = s1.index.union(s2.index)
    return (
        s1.reindex(index).to_numpy(dtype=float),
        s2.reindex(index).to_numpy(dtype=float),
    )


def complete_table(
    cells: dict[str, pd.Series],
    everyone: list[str],
    need: int,
    where: dict[str, str],
    planned: int | None = None,
) -> pd.DataFrame:
    """Participants x cells of participant means, complete participants only.

    Args:
        cells: Participant means of each cell of the hypothesis, by cell label.
        everyone: Every participant of the run.
        need: Fewest complete participants the plan accepts.
        where: Each cell's description (``"bayes in known"``) for the message.
        planned: The planned number of participants; absent ones are told apart.

    Returns:
        One row per complete participant (sorted), one column per cell.

    Raises:
        NotEvaluable: With fewer than ``need`` complete participants, naming who lacks what.
    """
    index = pd.Index(sorted(set(everyone).union(*(s.index for s in cells.values()))))
    table = pd.DataFrame({label: s.reindex(index) for label, s in cells.items()}, index=index)
    complete = table.notna().all(axis=1)
    if int(complete.sum()) < need:
        gaps = [
            f"{who} ({', '.join(where[c] for c in table.columns if pd.isna(table.at[who, c]))})"
            for who in table.index[~complete]
        ]
        missing = f"; missing or short of the planned trials: {'; '.join(gaps)}" if gaps else ""
        absent = max(0, (planned or 0) - len(index))
        absent_text = f"; {absent} planned participant(s) not recorded" if absent else ""
        total = max(len(index), planned or 0)
        raise NotEvaluable(
            f"{int(complete.sum())} of {total} participants complete, the plan needs "
            f"{need}{missing}{absent_text}"
        )
    return table[complete].astype(float)
