"""Per-trial metrics computed from the recorded control steps (DESIGN §9).

A recording holds one row per control step (:data:`analysis.schema.STEP_COLUMNS`,
several trials stacked) and one row per trial (control period, target, success).
The metrics are never recorded: :func:`analysis.load.load` computes them on read,
with the run-wide No-Assist reference time of the paper's effort measure.
:func:`trial_metrics` reduces the steps to one row per trial:

- ``input_time_s`` [s]: control period times the number of steps in which the
  joystick deflection ``||u_H||`` exceeds the deadband.
- ``duration_s`` [s]: control period times the number of steps.
- ``effort`` [-]: ``input_time_s / reference_time_s``, the paper's human effort
  (see :func:`effort` and :func:`reference_times`).
- ``motion_effort`` [rad]: ``sum_k (1 - beta_k) * ||q_k - q_{k-1}||``, the joint
  motion weighted by the human's share of the arbitration.
- ``authors_effort`` [rad]: the effort of the paper's authors' analysis code (parts
  2 and 3 of their study and their simulations). The steps are sampled every
  :data:`analysis.authors_effort.LOG_PERIOD` (the rate they logged at, first step kept); over every
  window of :data:`analysis.authors_effort.LOOKAHEAD` samples, ``sum (1 - (beta_k + beta_{k+5}) / 2)
  * ||q_{k+5} - q_k||_1``: the arm's joint motion over 0.5 s, weighted by the
  human's share at the window's ends. Not time: it counts how far the human moved
  the arm.
- ``authors_command_effort`` [rad/s]: their part-1 measure on the same samples,
  ``sum over t >= 2 s of (1 - beta) * ||a_H||_1``, the human's joint-velocity
  command weighted by the human's share.
- ``final_error_m`` [m]: distance from the last end-effector position to the
  trial's target.
- ``mean_beta`` [-]: mean arbitration weight of the assistant.
- ``conflict_fraction`` [-]: among the steps with human input, the share in which
  the human and the assistant push the joints apart (``a_H . a_R < 0``).
- ``faults`` and ``clamped_fraction``: safety-filter fail-safe steps (count) and
  the share of steps whose command the filter modified.
- ``success``: copied from the trials table.

Every reduction is vectorized over the steps; NaN in a recorded value propagates
into the metrics that use it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, TypeAlias, overload

import numpy as np
import pandas as pd

from analysis.authors_effort import authors_efforts
from analysis.errors import AnalysisError
from analysis.schema import (
    BASELINE,
    N_JOINTS,
    STATUS_CLAMPED,
    STATUS_FAULT,
    STEP_KEY,
    field,
)
from analysis.schema import STEP_COLUMNS as STEP_COLUMNS
from analysis.schema import vector_columns as vector_columns

_Numbers: TypeAlias = "float | np.ndarray | pd.Series"


class MetricsError(AnalysisError, ValueError):
    """A step or trials table cannot be turned into metrics (missing data, bad keys...)."""


METRIC_COLUMNS: tuple[str, ...] = (
    "input_time_s",
    "duration_s",
    "effort",
    "motion_effort",
    "authors_effort",
    "authors_command_effort",
    "final_error_m",
    "mean_beta",
    "conflict_fraction",
    "faults",
    "clamped_fraction",
    "success",
)
"""Columns of the table returned by :func:`trial_metrics`, in order."""

_Q = list(field("q").columns)
_Q_START = list(vector_columns("q_start", N_JOINTS))
_U_H = list(field("u_h").columns)
_A_H = list(field("a_h").columns)
_A_R = list(field("a_r").columns)
_EE = list(field("ee").columns)
_TARGET = ["target_x", "target_y", "target_z"]

METRIC_STEP_COLUMNS: tuple[str, ...] = (
    STEP_KEY,
    "t",
    *_Q,
    *_U_H,
    *_A_H,
    *_A_R,
    "beta",
    "filter_status",
    *_EE,
)
"""The step columns :func:`trial_metrics` reads (the others, e.g. ``a_safe``, may be absent)."""

METRIC_TRIAL_COLUMNS: tuple[str, ...] = ("trial", "dt", *_TARGET, "success")
"""The trial columns :func:`trial_metrics` needs (``reference_time_s``, ``q_start_*`` optional)."""

DERIVED_COLUMNS: tuple[str, ...] = tuple(
    c for c in ("reference_time_s", *METRIC_COLUMNS) if c not in ("duration_s", "success")
)
"""Trial columns computed from the steps, never recorded (older run folders stored them)."""

_STEP_NEEDS = list(METRIC_STEP_COLUMNS)
_TRIAL_NEEDS = list(METRIC_TRIAL_COLUMNS)


def _require(table: pd.DataFrame, columns: Iterable[str], what: str) -> None:
    if table.empty:
        raise MetricsError(f"the {what} table is empty")
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise MetricsError(f"the {what} table lacks columns {missing}")


def _ids(values: Iterable[Any]) -> str:
    unique = set(values)
    try:
        ordered = sorted(unique)
    except TypeError:  # keys of mixed types
        ordered = sorted(unique, key=str)
    return ", ".join(str(v) for v in ordered)


def _floats(table: pd.DataFrame, columns: list[str]) -> np.ndarray:
    """``table[columns].to_numpy(dtype=float, na_value=nan)``, column by column (no sub-frame)."""
    out = np.empty((len(table), len(columns)))
    for i, name in enumerate(columns):
        out[:, i] = table[name].to_numpy(dtype=float, na_value=np.nan)
    return out


def _in_step_order(steps: pd.DataFrame) -> bool:
    """Whether the rows run in strictly increasing (trial, t): sorted, with no time repeated.

    How recordings come (one trial after another, in time); a table that is not so,
    or whose trial ids do not compare, takes the general path of sorting and checking.
    """
    trial = steps["trial"].to_numpy()
    t = steps["t"].to_numpy(dtype=float)
    try:
        later = trial[1:] > trial[:-1]
        same = trial[1:] == trial[:-1]
    except TypeError:
        return False
    return bool(np.all(later | (same & (t[1:] > t[:-1]))))


def _as_floats(x: _Numbers) -> np.ndarray:
    if isinstance(x, pd.Series):
        return x.to_numpy(dtype=float, na_value=np.nan)
    return np.asarray(x, dtype=float)


@overload
def effort(input_time_s: float, reference_time_s: float) -> float: ...
@overload
def effort(input_time_s: pd.Series, reference_time_s: _Numbers) -> pd.Series: ...
@overload
def effort(input_time_s: _Numbers, reference_time_s: pd.Series) -> pd.Series: ...
@overload
def effort(
    input_time_s: np.ndarray | float, reference_time_s: np.ndarray | float
) -> np.ndarray | float: ...
def effort(input_time_s: _Numbers, reference_time_s: _Numbers) -> _Numbers:
    """Human effort: input time relative to the No-Assist completion time (elementwise).

    Args:
        input_time_s: Time with human input above the deadband [s].
        reference_time_s: Mean No-Assist completion time of the same
            participant and task [s].

    Returns:
        The ratio [-], NaN wherever the reference is NaN or not positive. With a
        pandas Series among the inputs the result is a Series (two Series are
        aligned on their index first); otherwise an array, or a float for two
        scalars.
    """
    if isinstance(input_time_s, pd.Series) and isinstance(reference_time_s, pd.Series):
        input_time_s, reference_time_s = input_time_s.align(reference_time_s)
    num = _as_floats(input_time_s)
    ref = _as_floats(reference_time_s)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(ref > 0.0, num / ref, np.nan)
    for x in (input_time_s, reference_time_s):
        if isinstance(x, pd.Series):
            return pd.Series(out, index=x.index, name="effort")
    return float(out) if out.ndim == 0 else out


def reference_times(
    trials: pd.DataFrame,
    by: Sequence[str] | str = ("participant", "task"),
    condition_col: str = "condition",
    baseline: str = BASELINE,
    time_col: str = "duration_s",
) -> pd.Series:
    """Mean baseline completion time of each group, mapped back to every trial.

    Only *successful* baseline trials enter the mean: a failed trial ends at the
    timeout, so its duration is a lower bound on the true completion time
    (censored) and would bias the reference towards the timeout.

    Args:
        trials: One row per trial, with the ``by`` columns, ``condition_col``,
            ``time_col`` [s] and a boolean ``success``.
        by: Columns that define a group (the paper: participant and task).
        condition_col: Column naming the assistance condition.
        baseline: Value of ``condition_col`` of the No-Assist trials.
        time_col: Completion time of a trial [s].

    Returns:
        ``reference_time_s`` [s] on the index of ``trials``: the same value for
        every trial of a group whatever its condition, NaN for a group with no
        successful baseline trial.

    Raises:
        MetricsError: If ``trials`` is empty or lacks a column.
    """
    keys = [by] if isinstance(by, str) else list(by)
    _require(trials, [*keys, condition_col, time_col, "success"], "trials")
    success = trials["success"].astype("boolean").fillna(False).astype(bool)
    base = trials[(trials[condition_col] == baseline) & success]
    times = pd.to_numeric(base[time_col]).astype(float)
    means = times.groupby([base[k] for k in keys]).mean().rename("reference_time_s")
    mapped = trials[keys].merge(means.reset_index(), on=keys, how="left")
    return pd.Series(
        mapped["reference_time_s"].to_numpy(dtype=float),
        index=trials.index,
        name="reference_time_s",
    )


def _validate_trials(trials: pd.DataFrame, trial_ids: np.ndarray) -> pd.DataFrame:
    """Check the trials table against the step table and index it by trial."""
    _require(trials, _TRIAL_NEEDS, "trials")
    given = [c for c in _Q_START if c in trials.columns]
    if given and len(given) != N_JOINTS:
        missing = [c for c in _Q_START if c not in given]
        raise MetricsError(f"the trials table has some q_start columns but lacks {missing}")
    duplicated = trials["trial"][trials["trial"].duplicated()]
    if len(duplicated):
        raise MetricsError(f"the trials table lists trials more than once: {_ids(duplicated)}")
    by_trial = trials.set_index("trial")
    unknown = pd.Index(trial_ids).difference(by_trial.index)
    if len(unknown):
        raise MetricsError(f"the steps hold trials missing from the trials table: {_ids(unknown)}")
    by_trial = by_trial.loc[trial_ids]
    dt = by_trial["dt"].to_numpy(dtype=float, na_value=np.nan)
    bad = ~(np.isfinite(dt) & (dt > 0.0))
    if bad.any():
        raise MetricsError(
            f"dt must be finite and positive [s]; not so for trials {_ids(trial_ids[bad])}"
        )
    return by_trial


def trial_metrics(
    steps: pd.DataFrame,
    trials: pd.DataFrame,
    deadband: float = 0.0,
    *,
    reference_time_s: float | None = None,
) -> pd.DataFrame:
    """Reduce a step table to one row of metrics per trial (DESIGN §9).

    The steps of a trial are put in time order first, so the row order of
    ``steps`` does not matter. The first step's joint motion is measured from the
    trial's ``q_start_0..6`` when the trials table has them (and they are
    finite), otherwise it counts as zero.

    Args:
        steps: One row per control step; needs ``trial``, ``t`` [s], ``q_*``
            [rad], ``u_h_*``, ``a_h_*`` and ``a_r_*`` [rad/s], ``beta``,
            ``filter_status`` and ``ee_*`` [m] (see :data:`STEP_COLUMNS`).
        trials: One row per trial; needs ``trial``, ``dt`` [s],
            ``target_x/y/z`` [m], ``success``, and optionally
            ``reference_time_s`` [s] (the effort's reference; NaN effort without
            it) and ``q_start_0..6`` [rad].
        deadband: A step has human input when ``||u_h|| > deadband``. The
            recorded ``u_h`` is already past the device deadband, so the default
            counts every nonzero deflection.
        reference_time_s: The No-Assist reference of every trial [s], in place
            of the trials table's ``reference_time_s`` column.

    Returns:
        The :data:`METRIC_COLUMNS` of every trial in ``steps``, indexed by
        ``trial`` in ascending order.

    Raises:
        MetricsError: If a table is empty or lacks a column, ``deadband`` is
            negative, a trial of ``steps`` is not in ``trials`` (or appears there
            twice), a ``dt`` is not positive, or a trial has missing or repeated
            step times.
    """
    if not (np.isfinite(deadband) and deadband >= 0.0):
        raise MetricsError(f"deadband must be finite and >= 0, got {deadband}")
    _require(steps, _STEP_NEEDS, "steps")
    untimed = steps["t"].isna()
    if untimed.any():
        raise MetricsError(f"steps without a time t in trials {_ids(steps['trial'][untimed])}")
    if not _in_step_order(steps):
        repeated = steps.duplicated(["trial", "t"])
        if repeated.any():
            raise MetricsError(f"repeated step times t in trials {_ids(steps['trial'][repeated])}")
        steps = steps.sort_values(["trial", "t"], kind="mergesort")
    trial = steps["trial"].to_numpy()
    first = np.r_[True, trial[1:] != trial[:-1]]
    last = np.r_[trial[1:] != trial[:-1], True]
    starts = np.flatnonzero(first)
    ids = trial[starts]
    by_trial = _validate_trials(trials, ids)
    n_steps = np.diff(np.r_[starts, len(trial)])

    def per_trial_sum(values: np.ndarray) -> np.ndarray:
        return np.add.reduceat(values.astype(float), starts)

    active = np.linalg.norm(_floats(steps, _U_H), axis=1) > deadband
    dot = np.einsum("ij,ij->i", _floats(steps, _A_H), _floats(steps, _A_R))
    conflict = active & (dot < 0.0)
    beta = steps["beta"].to_numpy(dtype=float, na_value=np.nan)
    status = steps["filter_status"].to_numpy()

    q = _floats(steps, _Q)
    q_prev = np.empty_like(q)
    q_prev[1:] = q[:-1]
    q_prev[first] = q[first]
    if all(c in by_trial.columns for c in _Q_START):
        q_start = _floats(by_trial, _Q_START)
        known = np.all(np.isfinite(q_start), axis=1)
        q_prev[starts[known]] = q_start[known]
    motion = (1.0 - beta) * np.linalg.norm(q - q_prev, axis=1)

    dt = by_trial["dt"].to_numpy(dtype=float)
    clock = steps["t"].to_numpy(dtype=float)  # the trial's time [s], from dt at its first step
    authors, authors_command = authors_efforts(clock, q, _floats(steps, _A_H), beta, starts, dt)
    n_input = per_trial_sum(active)
    input_time = dt * n_input
    if reference_time_s is not None:
        reference = np.full(len(ids), float(reference_time_s))
    elif "reference_time_s" in by_trial.columns:
        reference = by_trial["reference_time_s"].to_numpy(dtype=float, na_value=np.nan)
    else:
        reference = np.full(len(ids), np.nan)
    ee_last = _floats(steps, _EE)[last]
    target = _floats(by_trial, _TARGET)
    with np.errstate(divide="ignore", invalid="ignore"):
        conflict_fraction = np.where(n_input > 0, per_trial_sum(conflict) / n_input, 0.0)

    return pd.DataFrame(
        {
            "input_time_s": input_time,
            "duration_s": dt * n_steps,
            "effort": effort(input_time, reference),
            "motion_effort": per_trial_sum(motion),
            "authors_effort": authors,
            "authors_command_effort": authors_command,
            "final_error_m": np.linalg.norm(ee_last - target, axis=1),
            "mean_beta": per_trial_sum(beta) / n_steps,
            "conflict_fraction": conflict_fraction,
            "faults": np.add.reduceat((status == STATUS_FAULT).astype(np.int64), starts),
            "clamped_fraction": per_trial_sum(status == STATUS_CLAMPED) / n_steps,
            "success": by_trial["success"].to_numpy(),
        },
        index=pd.Index(ids, name="trial"),
        columns=list(METRIC_COLUMNS),
    )
