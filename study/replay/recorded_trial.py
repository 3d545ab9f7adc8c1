"""One recorded trial of a run folder: its row of the trials table, its steps, its scene."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from robot.scene import SceneConfig
from study.errors import UsageError


@dataclass(frozen=True, eq=False)
class RecordedTrial:
    """A trial as recorded.

    Attributes:
        run: The run folder.
        row: The trial's row of the trials table (participant, task, condition...).
        steps: Its control steps, in order (columns of :data:`analysis.schema.STEP_COLUMNS`).
        scene: The scene layout of the run's protocol.
    """

    run: Path
    row: dict[str, Any] = field(repr=False)
    steps: pd.DataFrame = field(repr=False)
    scene: SceneConfig = field(repr=False)

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return float(self.row["dt"])

    def column(self, name: str) -> np.ndarray:
        """A step field as an array: (steps,) for a scalar, (steps, width) for a vector."""
        from analysis.schema import field as step_field

        cols = list(step_field(name).columns)
        values = self.steps[cols].to_numpy()
        return values[:, 0] if len(cols) == 1 else values


def load_trial(run: str | Path, trial_id: str, participant: str | None = None) -> RecordedTrial:
    """Read one trial of a run folder.

    Args:
        run: The run folder.
        trial_id: The trial's id (``learn-004``).
        participant: Its participant; may be left out when only one has that id.

    Raises:
        UsageError: If the trial is unknown, ambiguous without ``participant``,
            or has no steps (a skipped trial); the message lists the choices.
        RunFolderError: If the run folder cannot be read.
    """
    from analysis.load import load

    recorded = load(run)
    trials = recorded.all_trials
    rows = trials[trials["trial_id"].astype(str) == trial_id]
    if participant is not None:
        known = ", ".join(recorded.participants)
        if participant not in recorded.participants:
            raise UsageError(f"no participant {participant!r} in {run} (known: {known})")
        rows = rows[rows["participant"].astype(str) == participant]
    if rows.empty:
        ids = sorted(set(trials["trial_id"].astype(str)))
        shown = ", ".join(ids[:12]) + (", ..." if len(ids) > 12 else "")
        who = f" of {participant}" if participant else ""
        raise UsageError(f"no trial {trial_id!r}{who} in {run} (known: {shown})")
    if len(rows) > 1:
        who = ", ".join(sorted(rows["participant"].astype(str)))
        raise UsageError(f"trial {trial_id!r} is recorded for {who}: choose with --participant")
    row = {str(k): v for k, v in rows.iloc[0].items()}
    steps = recorded.steps_of(str(row["participant"]))
    steps = steps[steps["trial_id"].astype(str) == trial_id].reset_index(drop=True)
    if steps.empty:
        raise UsageError(
            f"trial {row['participant']}/{trial_id} has no steps to replay "
            f"(outcome {row.get('outcome')!r})"
        )
    scene = SceneConfig.from_mapping(recorded.protocol.get("scene") or {})
    return RecordedTrial(Path(run), row, steps, scene)
