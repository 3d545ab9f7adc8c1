"""The recording schema: every column a run folder holds, defined once (DESIGN §1, §8).

A run records what was *measured*; everything derived from it (effort, the
No-Assist reference times, input time, conflict...) is computed on read by
:mod:`analysis.metrics`. Three tables make a recording:

- the **steps** (``steps/<participant>.parquet``): one row per control step of
  DESIGN §2, described by :data:`STEP_FIELDS` (a field is a scalar or a vector
  spread over ``name_0 .. name_{n-1}`` columns; the hand's position is
  ``ee_x, ee_y, ee_z``);
- the **trials** (``trials.parquet``): one row per trial, :data:`TRIAL_COLUMNS`;
- the **survey** (``survey.parquet``): one row per answered item, :data:`SURVEY_COLUMNS`.

The trial recorder (``study``), the runner's resume path, the run store and
:func:`analysis.load` all read their column names, widths and dtypes from here.
The filter status codes mirror ``robot``'s ``FilterStatus`` (a test checks it).

This module imports nothing but numpy, so any package may use it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

N_JOINTS = 7
"""Arm joints of the Panda."""

N_INPUT = 3
"""Axes of the joystick command ``u_h`` (Cartesian x, y, z)."""

STATUS_PASS = 0
"""``filter_status``: the command passed the safety filter unchanged."""
STATUS_CLAMPED = 1
"""``filter_status``: the filter changed the command to keep a limit."""
STATUS_FAULT = 2
"""``filter_status``: the filter used its fail-safe command."""

FILTER_STATUS: Mapping[int, str] = MappingProxyType(
    {STATUS_PASS: "pass", STATUS_CLAMPED: "clamped", STATUS_FAULT: "fault"}
)
"""Every ``filter_status`` code with its name."""


@dataclass(frozen=True)
class Field:
    """One quantity recorded at every control step.

    Attributes:
        name: The field's name in a trial's step arrays (``q``, ``beta``...).
        width: 1 for a scalar per step, else the vector's length.
        dtype: The numpy dtype the field is recorded with.
        unit: Unit of the values (empty where it has none).
        doc: What the field is.
    """

    name: str
    width: int
    dtype: type
    unit: str
    doc: str

    @property
    def columns(self) -> tuple[str, ...]:
        """The field's columns in a flat step table."""
        if self.width == 1:
            return (self.name,)
        if self.name == "ee":
            return ("ee_x", "ee_y", "ee_z")
        return vector_columns(self.name, self.width)

    def empty(self, rows: int) -> np.ndarray:
        """A zeroed array for ``rows`` steps of this field."""
        shape = (rows,) if self.width == 1 else (rows, self.width)
        return np.zeros(shape, dtype=self.dtype)


def vector_columns(prefix: str, n: int) -> tuple[str, ...]:
    """Names of the columns that hold one vector, ``prefix_0 .. prefix_{n-1}``.

    Args:
        prefix: Name of the vector, e.g. ``"q"``.
        n: Number of components (0 gives no column).

    Returns:
        The column names in component order.
    """
    return tuple(f"{prefix}_{i}" for i in range(max(n, 0)))


STEP_FIELDS: tuple[Field, ...] = (
    Field("t", 1, np.float64, "s", "time since the trial started, at the end of the step"),
    Field("q", N_JOINTS, np.float64, "rad", "joint positions after the step"),
    Field("u_h", N_INPUT, np.float64, "", "the person's joystick command, in [-1, 1]"),
    Field("button", 1, np.bool_, "", "the joystick's gripper button"),
    Field("a_h", N_JOINTS, np.float64, "rad/s", "the person's command in joint space"),
    Field("a_r", N_JOINTS, np.float64, "rad/s", "the assistant's proposal"),
    Field("beta", 1, np.float64, "", "the arbitration: the robot's share of the blend"),
    Field("a", N_JOINTS, np.float64, "rad/s", "the blended command (paper Eq. 2)"),
    Field("a_safe", N_JOINTS, np.float64, "rad/s", "the command after the safety filter"),
    Field("filter_status", 1, np.int8, "", "the filter's outcome (see FILTER_STATUS)"),
    Field("ee", 3, np.float64, "m", "the end effector's position after the step"),
    Field("progress", 1, np.float64, "", "task progress after the step, 0 to 1"),
    Field("grasped", 1, np.bool_, "", "whether the hand holds the task's object"),
)
"""The fields of one control step (DESIGN §2), in recording order."""

STEP_WIDTHS: Mapping[str, int] = MappingProxyType({f.name: f.width for f in STEP_FIELDS})
"""Field name -> width (1 = a scalar per step)."""

STEP_KEY = "trial"
"""Column of a step table that holds the trial's index within its phase."""

STEP_COLUMNS: tuple[str, ...] = (STEP_KEY, *(c for f in STEP_FIELDS for c in f.columns))
"""Columns of a trial's step table (``steps/*.parquet`` adds participant and trial_id)."""

STEP_DTYPES: Mapping[str, np.dtype] = MappingProxyType(
    {STEP_KEY: np.dtype(np.int64)} | {c: np.dtype(f.dtype) for f in STEP_FIELDS for c in f.columns}
)
"""Column -> numpy dtype of a step table."""


def field(name: str) -> Field:
    """The step field called ``name``.

    Raises:
        KeyError: If no step field has that name (the message lists them).
    """
    for f in STEP_FIELDS:
        if f.name == name:
            return f
    raise KeyError(f"no step field {name!r} (known: {', '.join(STEP_WIDTHS)})")


ID_COLUMNS: tuple[str, ...] = ("participant", "trial_id")
"""The key of a trial in a run (also put in front of every step row)."""

TRIAL_COLUMNS: tuple[str, ...] = (
    "participant",
    "trial_id",
    "seed",
    "trial",
    "task",
    "outcome",
    "success",
    "dt",
    "target_x",
    "target_y",
    "target_z",
    *vector_columns("q_start", N_JOINTS),
    "duration_s",
    "phase",
    "condition",
    "repetition",
    "attempt",
    "model_round",
    "wall_duration_s",
)
"""Columns of every ``trials.parquet``, in order: what each trial measured, nothing derived.

``success`` is NaN for a skipped trial; ``model_round`` is -1 for a trial without
a learned model; ``wall_duration_s`` is the machine's time (it varies run to run).
"""

OPTIONAL_TRIAL_COLUMNS: tuple[str, ...] = ("practice", "achieved_hz")
"""Trial columns only some runs have, after :data:`TRIAL_COLUMNS`.

``practice`` is there only in runs whose protocol has a practice phase (True for
that phase's trials); ``achieved_hz`` (control steps per wall-clock second) only
in runs with trials paced to the wall clock (NaN for the others of the same table).
"""

WALL_COLUMNS: tuple[str, ...] = ("wall_duration_s", "achieved_hz")
"""Trial columns that measure the machine, not the study (differ between equal runs)."""

OUTCOMES: tuple[str, ...] = ("success", "timeout", "aborted", "skipped")
"""Every value of a trial's ``outcome``."""

SURVEY_COLUMNS: tuple[str, ...] = ("participant", "scale", "item", "value", "synthetic")
"""Columns of ``survey.parquet``."""

BASELINE = "noassist"
"""Condition of the No-Assist trials, the reference of the effort measure."""

CONDITIONS: Mapping[str, str] = MappingProxyType(
    {
        "noassist": "the human alone (beta = 0)",
        "bayes": "policy blending over the known goal set (Dragan & Srinivasa 2013)",
        "sari": "the learned assistant, trained on the phase's data scope",
        "sari_task": "the learned assistant trained on this task's data only (Ours (task))",
        "sari_all": "the learned assistant trained on all data (Ours (all))",
        "dagger": "behaviour cloning from the history, aggregated data",
        "dropout": "DropoutDAgger: MC-dropout variance sets beta",
    }
)
"""Every condition by name, with what it is."""

MODEL_CONDITIONS: tuple[str, ...] = ("sari", "sari_task", "sari_all", "dagger", "dropout")
"""Conditions that need a model trained on recorded interactions."""
