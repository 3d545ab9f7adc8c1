"""One recorded run as tables: :class:`Run`, what :func:`analysis.load.load` returns."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa

from analysis.errors import AnalysisError
from analysis.load.files import (
    KEYS,
    STEPS,
    CorruptFileError,
    RunFolderError,
    read_parquet,
    to_pandas,
)

_KEYS = list(KEYS)


def unique_values(values: pd.Series) -> tuple[str, ...]:
    """Distinct values in order of first appearance."""
    return tuple(str(v) for v in pd.unique(values.dropna()))


@dataclass(frozen=True, eq=False)
class Run:
    """One recorded run: its metadata and tables.

    Attributes:
        folder: The run folder.
        meta: ``meta.json``: the resolved protocol under ``"protocol"``, ``"seed"``,
            ``"protocol_sha256"``, ``"versions"``...
        trials: One row per trial that counts (the last attempt, not skipped),
            with every metric of :data:`analysis.metrics.METRIC_COLUMNS` computed
            from the steps, effort against the whole run's No-Assist reference
            (see :mod:`analysis.load`).
        survey: One row per survey answer (:data:`analysis.schema.SURVEY_COLUMNS`); empty when the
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
        tables = [read_parquet(self.step_files[p], cols) for p in self.participants]
        if not tables:
            return pd.DataFrame({k: pd.Series(dtype="str") for k in cols or _KEYS})
        try:
            table = pa.concat_tables(tables, promote_options="permissive")
        except pa.ArrowException as exc:
            raise CorruptFileError(self.folder / STEPS, f"step tables disagree ({exc})") from exc
        return to_pandas(table)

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
        return to_pandas(read_parquet(self.step_files[participant], cols))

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
        recorded = set(unique_values(self.trials["phase"]))
        ordered = [str(p.get("name")) for p in self.protocol.get("phases", []) if "name" in p]
        rest = [p for p in unique_values(self.trials["phase"]) if p not in ordered]
        return tuple(p for p in [*ordered, *rest] if p in recorded)

    @property
    def conditions(self) -> tuple[str, ...]:
        """Conditions with recorded trials, in order of first appearance."""
        return unique_values(self.trials["condition"])

    @property
    def tasks(self) -> tuple[str, ...]:
        """Tasks with recorded trials, in order of first appearance."""
        return unique_values(self.trials["task"])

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
