"""Read a run folder written by ``sari run`` into tables for analysis (DESIGN §8).

A run folder holds ``meta.json``, ``trials.parquet``, ``steps/<participant>.parquet``
and, once the survey ran, ``survey.parquet`` (``journal.jsonl``, ``models/`` and
``parts/`` are the recorder's and are not read here). :func:`load` reads the
metadata, the trials and the survey at once and the steps on first use: the
step tables hold one row per control step (about a million rows for the paper's
ten participants), and most analyses never touch them.

The runner stores each trial's effort against the No-Assist reference known
*when the trial ran*, which is NaN for an assisted trial that came before any
successful No-Assist trial of its task. :func:`load` recomputes ``effort``
against the reference of the whole run: the participant's mean successful
No-Assist completion time of the task over all their No-Assist trials
(:func:`analysis.metrics.reference_times`). The stored values are kept as
``effort_online`` and ``reference_time_s_online``.

Real sessions may hold skipped trials (``outcome == "skipped"``, no steps) and
redone ones (``attempt`` 0, 1... of the same ``trial`` of a phase). Only the
last attempt of each trial that ran *counts*, and practice trials (``practice``
True) do not: :attr:`Run.trials` holds the rows that count and
:attr:`Run.all_trials` every recorded row with an ``included`` flag.
The No-Assist reference is computed over the trials that count.

Example::

    from analysis.load import load

    run = load("runs/paper")
    run.trials.groupby(["phase", "condition"])["effort"].mean()
    run.steps_of("S01", columns=["trial_id", "t", "beta"])
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from analysis.errors import AnalysisError
from analysis.metrics import effort, reference_times

META, TRIALS, SURVEY, STEPS = "meta.json", "trials.parquet", "survey.parquet", "steps"

TRIAL_COLUMNS: tuple[str, ...] = (
    "participant",
    "trial_id",
    "phase",
    "task",
    "condition",
    "success",
    "duration_s",
    "input_time_s",
)
"""Columns :func:`load` needs in ``trials.parquet`` (the others are kept as they are)."""

SURVEY_COLUMNS: tuple[str, ...] = ("participant", "scale", "item", "value", "synthetic")
"""Columns of the survey table (also those of the empty table of a run without survey)."""

BASELINE = "noassist"
"""Condition of the No-Assist trials, the reference of the effort measure."""

_KEYS = ["participant", "trial_id"]


class RunFolderError(AnalysisError):
    """A run folder, or one of its files, cannot be read.

    Attributes:
        path: The file (or folder) at fault.
    """

    def __init__(self, path: Path, reason: str) -> None:
        super().__init__(f"{path}: {reason}")
        self.path = path


class MissingFileError(RunFolderError, FileNotFoundError):
    """A file the run folder must hold is not there."""


class CorruptFileError(RunFolderError, ValueError):
    """A file of the run folder is there but unreadable or lacks what it must hold."""


def _read_meta(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise MissingFileError(path, "missing: not a sari run folder (no meta.json)")
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CorruptFileError(path, f"not valid JSON ({exc})") from exc
    if not isinstance(meta, dict):
        raise CorruptFileError(path, f"expected a JSON object, got {type(meta).__name__}")
    return meta


def _read_parquet(path: Path, columns: Sequence[str] | None = None) -> pa.Table:
    if not path.is_file():
        raise MissingFileError(path, "missing")
    try:
        if columns is not None:
            schema = pq.read_schema(path)
            absent = [c for c in columns if c not in schema.names]
            if absent:
                raise CorruptFileError(path, f"lacks columns {absent} (has {schema.names})")
        return pq.read_table(path, columns=None if columns is None else list(columns))
    except (OSError, pa.ArrowException) as exc:
        raise CorruptFileError(path, f"not a readable parquet file ({exc})") from exc


def _check_footer(path: Path) -> None:
    """Read the parquet footer only: a missing or truncated file fails here, cheaply."""
    if not path.is_file():
        raise MissingFileError(path, "missing: every participant of the trials table has one")
    try:
        pq.read_metadata(path)
    except (OSError, pa.ArrowException) as exc:
        raise CorruptFileError(path, f"not a readable parquet file ({exc})") from exc


def _to_pandas(table: pa.Table) -> pd.DataFrame:
    return table.to_pandas(split_blocks=True)


def _with_offline_effort(trials: pd.DataFrame, path: Path) -> pd.DataFrame:
    missing = [c for c in TRIAL_COLUMNS if c not in trials.columns]
    if missing:
        raise CorruptFileError(path, f"lacks columns {missing}")
    duplicated = trials.duplicated(_KEYS)
    if duplicated.any():
        dup = trials.loc[duplicated, _KEYS].astype(str).agg("/".join, axis=1)
        raise CorruptFileError(path, f"lists trials more than once: {', '.join(dup)}")
    out = trials.copy()
    out["included"] = _included(out)
    if "effort" in out.columns:
        out["effort_online"] = out["effort"]
    if "reference_time_s" in out.columns:
        out["reference_time_s_online"] = out["reference_time_s"]
    if out.empty:
        out["reference_time_s"] = pd.Series(dtype=float)
        out["effort"] = pd.Series(dtype=float)
        return out
    reference = reference_times(out[out["included"]], baseline=BASELINE)
    out["reference_time_s"] = reference.reindex(out.index)
    if (~out["included"]).any():  # superseded attempts get their trial's reference too
        keys = out[["participant", "task"]].apply(tuple, axis=1)
        per_key = dict(zip(keys[out["included"]], reference, strict=True))
        out["reference_time_s"] = [per_key.get(k, float("nan")) for k in keys]
    out["effort"] = effort(
        out["input_time_s"].astype(float), out["reference_time_s"].astype(float)
    ).astype(float)
    return out


def _included(trials: pd.DataFrame) -> pd.Series:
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


def _empty_survey() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "participant": pd.Series(dtype="str"),
            "scale": pd.Series(dtype="str"),
            "item": pd.Series(dtype="str"),
            "value": pd.Series(dtype="float64"),
            "synthetic": pd.Series(dtype="bool"),
        }
    )


def _read_survey(path: Path) -> pd.DataFrame:
    if not path.exists():
        return _empty_survey()
    return _to_pandas(_read_parquet(path, SURVEY_COLUMNS))


def _unique(values: pd.Series) -> tuple[str, ...]:
    """Distinct values in order of first appearance."""
    return tuple(str(v) for v in pd.unique(values.dropna()))


@dataclass(frozen=True, eq=False)
class Run:
    """One recorded run: its metadata and tables.

    Attributes:
        folder: The run folder.
        meta: ``meta.json``: the resolved protocol under ``"protocol"``, ``"seed"``,
            ``"protocol_sha256"``, ``"versions"``...
        trials: One row per trial that counts (the last attempt, not skipped, not practice),
            ``effort`` recomputed against the whole run's No-Assist reference
            (see the module docstring).
        survey: One row per survey answer (:data:`SURVEY_COLUMNS`); empty when the
            run has no survey.
        step_files: The step table of each participant, by participant.
        all_trials: Every recorded trial row, skipped and superseded attempts
            included, with a boolean ``included``.
    """

    folder: Path
    meta: dict[str, Any] = field(repr=False)
    trials: pd.DataFrame = field(repr=False)
    survey: pd.DataFrame = field(repr=False)
    step_files: dict[str, Path] = field(repr=False)
    all_trials: pd.DataFrame = field(repr=False, default_factory=pd.DataFrame)

    @cached_property
    def steps(self) -> pd.DataFrame:
        """Every control step of every participant (read on first use, then kept)."""
        return self.step_table()

    def step_table(self, columns: Sequence[str] | None = None) -> pd.DataFrame:
        """The steps of every participant, reading only ``columns`` (plus the trial keys).

        Args:
            columns: Step columns to read (default: all).

        Returns:
            One row per control step, participant by participant.

        Raises:
            RunFolderError: If a step file is missing, unreadable or lacks a column.
        """
        cols = None if columns is None else list(dict.fromkeys([*_KEYS, *columns]))
        tables = [_read_parquet(self.step_files[p], cols) for p in self.participants]
        if not tables:
            return pd.DataFrame({k: pd.Series(dtype="str") for k in cols or _KEYS})
        try:
            table = pa.concat_tables(tables, promote_options="permissive")
        except pa.ArrowException as exc:
            raise CorruptFileError(self.folder / STEPS, f"step tables disagree ({exc})") from exc
        return _to_pandas(table)

    def steps_of(self, participant: str, columns: Sequence[str] | None = None) -> pd.DataFrame:
        """The steps of one participant.

        Args:
            participant: Pseudonym, one of :attr:`participants`.
            columns: Step columns to read (default: all).

        Returns:
            One row per control step of that participant.

        Raises:
            RunFolderError: If the participant is unknown or the file unreadable.
        """
        if participant not in self.step_files:
            raise RunFolderError(
                self.folder / STEPS / f"{participant}.parquet",
                f"no participant {participant!r} in this run "
                f"(known: {', '.join(self.participants) or 'none'})",
            )
        if "steps" in self.__dict__:
            frame: pd.DataFrame = self.__dict__["steps"]
            rows = frame[frame["participant"] == participant]
            return rows if columns is None else rows[list(dict.fromkeys([*_KEYS, *columns]))]
        cols = None if columns is None else list(dict.fromkeys([*_KEYS, *columns]))
        return _to_pandas(_read_parquet(self.step_files[participant], cols))

    @property
    def protocol(self) -> dict[str, Any]:
        """The resolved protocol the run was made with (empty if not recorded)."""
        protocol = self.meta.get("protocol")
        return protocol if isinstance(protocol, dict) else {}

    @property
    def name(self) -> str:
        """The run folder's name."""
        return self.folder.name

    @property
    def seed(self) -> int | None:
        """The run seed."""
        seed = self.meta.get("seed")
        return None if seed is None else int(seed)

    @property
    def participants(self) -> tuple[str, ...]:
        """Pseudonyms of the participants with recorded trials, sorted."""
        return tuple(sorted(self.step_files))

    @property
    def phases(self) -> tuple[str, ...]:
        """Phases with recorded trials, in protocol order."""
        recorded = set(_unique(self.trials["phase"]))
        ordered = [str(p.get("name")) for p in self.protocol.get("phases", []) if "name" in p]
        rest = [p for p in _unique(self.trials["phase"]) if p not in ordered]
        return tuple(p for p in [*ordered, *rest] if p in recorded)

    @property
    def conditions(self) -> tuple[str, ...]:
        """Conditions with recorded trials, in order of first appearance."""
        return _unique(self.trials["condition"])

    @property
    def tasks(self) -> tuple[str, ...]:
        """Tasks with recorded trials, in order of first appearance."""
        return _unique(self.trials["task"])

    @property
    def synthetic_survey(self) -> bool:
        """Whether any survey answer comes from a synthetic responder."""
        if self.survey.empty:
            return False
        return bool(self.survey["synthetic"].astype("boolean").fillna(False).any())

    def phase(self, name: str) -> dict[str, Any]:
        """The protocol's entry of phase ``name``.

        Raises:
            AnalysisError: If the protocol has no such phase.
        """
        for entry in self.protocol.get("phases", []):
            if entry.get("name") == name:
                return dict(entry)
        known = [str(p.get("name")) for p in self.protocol.get("phases", [])]
        raise AnalysisError(f"no phase {name!r} in the protocol (known: {', '.join(known)})")


def load(run_dir: str | Path, *, steps: bool = False) -> Run:
    """Load a run folder.

    Reads ``meta.json``, ``trials.parquet`` and ``survey.parquet`` and checks that
    every participant's step file is there and has a readable footer; the steps
    themselves are read on first use of :attr:`Run.steps`.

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
    meta = _read_meta(folder / META)
    trials_path = folder / TRIALS
    if not trials_path.is_file():
        hint = " (the run did not finish: `sari resume` completes it)"
        raise MissingFileError(
            trials_path, "missing" + (hint if (folder / "parts").is_dir() else "")
        )
    trials = _with_offline_effort(_to_pandas(_read_parquet(trials_path)), trials_path)
    survey = _read_survey(folder / SURVEY)
    step_files: dict[str, Path] = {}
    for participant in sorted(_unique(trials["participant"])):
        path = folder / STEPS / f"{participant}.parquet"
        _check_footer(path)
        step_files[participant] = path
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
    try:
        table = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CorruptFileError(path, f"not valid JSON ({exc})") from exc
    if not isinstance(table, dict) or "experiment" not in table:
        raise CorruptFileError(path, "expected a JSON object with an 'experiment' key")
    return table
