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


def means(trials: pd.DataFrame, phase: str, condition: str, dv: str) -> pd.Series:
    """Participant means of ``dv`` over the trials of (phase, condition)."""
    return rows_of(trials, phase, condition, dv).groupby("participant")[dv].mean()


def pair(s1: pd.Series, s2: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    """Two participant series aligned on the union of participants (NaN where absent)."""
    index = s1.index.union(s2.index)
    return (
        s1.reindex(index).to_numpy(dtype=float),
        s2.reindex(index).to_numpy(dtype=float),
    )


def complete_table(
    cells: dict[str, pd.Series], everyone: list[str], need: int, where: dict[str, str]
) -> pd.DataFrame:
    """Participants x cells of participant means, complete participants only.

    Args:
        cells: Participant means of each cell of the hypothesis, by cell label.
        everyone: Every participant of the run.
        need: Fewest complete participants the plan accepts.
        where: Each cell's description (``"bayes in known"``) for the message.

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
        missing = f"; missing: {'; '.join(gaps)}" if gaps else ""
        raise NotEvaluable(
            f"{int(complete.sum())} of {len(index)} participants complete, the plan needs "
            f"{need}{missing}"
        )
    return table[complete].astype(float)
