"""A small run folder with every schema column, for the export and replay tests.

``write_schema_run(folder)`` writes two participants' trials (one of them
skipped, so without steps) whose step tables hold every column of
:data:`analysis.schema.STEP_COLUMNS` with seeded random values on the 50 Hz
grid, joint positions near the home pose (so a replay shows a sensible arm).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.schema import STEP_FIELDS, TRIAL_COLUMNS, vector_columns
from support.smoke_run import write_journal_header

DT = 0.02
HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
# participant, trial_id, task, condition, steps (0: skipped)
SCHEMA_TRIALS = [
    ("P1", "learn-000", "cup", "noassist", 12),
    ("P1", "learn-001", "drawer", "sari", 9),
    ("P1", "learn-002", "cup", "sari", 0),
    ("P2", "learn-000", "glass", "sari", 7),
    ("P2", "learn-001", "soup_can", "bayes", 5),
]
META = {
    "format_version": 1,
    "created": "2026-01-01T00:00:00+00:00",
    "protocol_sha256": "1" * 64,
    "versions": {"python": "3.11", "sari": "0.1.0"},
    "code_revision": {"commit": "a" * 40, "dirty": False, "method": "git"},
    "seed": 5,
    "participants": 2,
    "protocol": {"study": "schema", "version": "1", "scene": {}, "phases": [{"name": "learn"}]},
}


def _steps(rng: np.random.Generator, row: dict, n: int) -> pd.DataFrame:
    data: dict[str, object] = {"participant": row["participant"], "trial_id": row["trial_id"]}
    data["trial"] = np.full(n, row["trial"], dtype=np.int64)
    for f in STEP_FIELDS:
        if f.name == "t":
            values = DT * np.arange(1, n + 1)
        elif f.name == "q":
            values = HOME + np.cumsum(rng.normal(0, 0.01, (n, 7)), axis=0)
        elif f.name == "progress":
            values = np.linspace(0.1, 1.0, n)
        elif f.dtype is np.bool_:
            values = rng.random(n if f.width == 1 else (n, f.width)) < 0.5
        elif f.dtype is np.int8:
            values = rng.integers(0, 3, n).astype(np.int8)
        else:
            values = rng.normal(0, 1, n if f.width == 1 else (n, f.width))
        if f.name == "grasped":
            values = np.arange(n) >= n // 2
        if f.name == "beta":
            values = np.linspace(0.0, 0.9, n)
        values = np.asarray(values, dtype=f.dtype)
        if f.width == 1:
            data[f.name] = values
        else:
            for i, column in enumerate(f.columns):
                data[column] = values[:, i]
    return pd.DataFrame(data)


def schema_trials() -> pd.DataFrame:
    """The trials table of the schema run."""
    rows = []
    for k, (participant, trial_id, task, condition, n) in enumerate(SCHEMA_TRIALS):
        row = {
            "participant": participant,
            "trial_id": trial_id,
            "seed": 1000 + k,
            "trial": int(trial_id.split("-")[1]),
            "task": task,
            "outcome": "success" if n else "skipped",
            "success": True if n else np.nan,
            "dt": DT,
            "target_x": 0.4,
            "target_y": 0.0,
            "target_z": 0.1,
            "duration_s": DT * n,
            "phase": "learn",
            "condition": condition,
            "repetition": k % 2,
            "attempt": 0,
            "model_round": -1 if condition == "noassist" else 1,
            "wall_duration_s": 0.1,
        }
        for i, column in enumerate(vector_columns("q_start", 7)):
            row[column] = HOME[i] + 0.001 * k
        rows.append(row)
    frame = pd.DataFrame(rows)
    return frame[list(TRIAL_COLUMNS)]


def write_schema_run(folder: Path, seed: int = 0) -> Path:
    """Write the schema run into ``folder`` (created) and return it."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "meta.json").write_text(json.dumps(META, indent=2))
    write_journal_header(folder, META)
    trials = schema_trials()
    trials.to_parquet(folder / "trials.parquet", index=False)
    (folder / "steps").mkdir(exist_ok=True)
    for participant in ("P1", "P2"):
        parts = [
            _steps(rng, row, n)
            for row, (*_, n) in zip(trials.to_dict("records"), SCHEMA_TRIALS, strict=True)
            if row["participant"] == participant and n
        ]
        pd.concat(parts, ignore_index=True).to_parquet(
            folder / "steps" / f"{participant}.parquet", index=False
        )
    return folder
