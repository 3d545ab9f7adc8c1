"""What a run folder already holds of one participant, and rebuilding a session from it.

Resuming never runs a journaled trial again: :func:`recorded_of` reads its row
and steps from the store, and :func:`interaction_from_record` rebuilds the
interaction the models train on exactly as the trial loop built it, so a
resumed participant fits the same models as an uninterrupted one.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from analysis.schema import ID_COLUMNS, N_JOINTS, vector_columns
from assist.data import Interaction
from study.store import RunStore

_Q = list(vector_columns("q", N_JOINTS))
_A_H = list(vector_columns("a_h", N_JOINTS))
_Q_START = list(vector_columns("q_start", N_JOINTS))


@dataclass
class Recorded:
    """What a store already holds of one participant.

    Attributes:
        rows: Trial id -> the trial's recorded row.
        steps: Trial id -> the trial's steps (without the id columns).
        models: Training rounds with a committed checkpoint.
        surveyed: Whether the survey is recorded.
    """

    rows: dict[str, dict[str, Any]] = field(default_factory=dict)
    steps: dict[str, pd.DataFrame] = field(default_factory=dict)
    models: set[int] = field(default_factory=set)
    surveyed: bool = False

    @property
    def phases(self) -> set[str]:
        """Phases with a recorded trial that ran (not skipped)."""
        return {str(row["phase"]) for row in self.rows.values() if row.get("outcome") != "skipped"}


def recorded_of(store: RunStore, participant: str) -> Recorded:
    """Everything ``store`` holds of ``participant``."""
    out = Recorded()
    done = {t for p, t in store.done() if p == participant}
    out.models = {r for p, r in store.models() if p == participant}
    out.surveyed = participant in store.surveyed()
    if not done:
        return out
    trials = store.trials()
    for row in trials[trials["participant"] == participant].to_dict("records"):
        out.rows[str(row["trial_id"])] = {str(k): v for k, v in row.items()}
    steps = store.steps(participant)
    for trial_id, frame in steps.groupby("trial_id", sort=False):
        out.steps[str(trial_id)] = frame.drop(columns=list(ID_COLUMNS)).reset_index(drop=True)
    return out


def interaction_from_record(row: Mapping[str, Any], steps: pd.DataFrame) -> Interaction:
    """The interaction of a recorded trial, as :meth:`TrialResult.interaction` built it."""
    q_start = np.array([row[c] for c in _Q_START], dtype=np.float64)
    if len(steps):
        # C order, as a trial's own arrays: numpy's reductions sum in an order
        # that depends on the memory layout, and the models must not see a difference
        q = np.ascontiguousarray(steps[_Q].to_numpy(dtype=np.float64))
        a_h = np.ascontiguousarray(steps[_A_H].to_numpy(dtype=np.float64))
        q_before = np.vstack([q_start[None, :], q[:-1]])
    else:
        q_before, a_h = q_start[None, :], np.zeros((1, N_JOINTS))
    return Interaction(q=q_before, a_h=a_h, task=str(row["task"]), dt=float(row["dt"]))
