"""What tests of whole runs share: the measured trial table, and whether CI runs them.

``wall_*`` columns hold wall-clock times, which differ between any two runs;
every other column of ``trials.parquet`` is measured and must repeat exactly
for the same seed.
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")
"""True under CI (a test that cannot run there must still fail, not skip)."""


def measured_trials(folder: Path) -> pd.DataFrame:
    """``trials.parquet`` of a run folder without its wall-clock columns."""
    trials = pd.read_parquet(Path(folder) / "trials.parquet")
    return trials.drop(columns=[c for c in trials.columns if c.startswith("wall_")])
