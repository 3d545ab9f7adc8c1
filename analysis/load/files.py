"""The files of a run folder: the errors that name them, and their readers.

The file names are :mod:`analysis.layout`'s (re-exported here). A run folder
holds ``meta.json``, ``trials.parquet``, ``steps/<participant>.parquet`` and,
once the survey ran, ``survey.parquet`` (``journal.jsonl``, ``models/`` and
``parts/`` are the recorder's and are not read here). Every reader raises a
:class:`RunFolderError` that names the file at fault.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from analysis.errors import AnalysisError
from analysis.layout import FINISHED, META, STEPS, SURVEY, TRIALS
from analysis.schema import SURVEY_COLUMNS

KEYS: tuple[str, ...] = ("participant", "trial_id")
"""The key of a trial in a run (also in front of every step row)."""

_SURVEY_DTYPES = {
    "participant": "str",
    "scale": "str",
    "item": "str",
    "value": "float64",
    "synthetic": "bool",
}


__all__ = [
    "FINISHED",
    "KEYS",
    "META",
    "STEPS",
    "SURVEY",
    "TRIALS",
    "CorruptFileError",
    "MissingFileError",
    "RunFolderError",
    "check_footer",
    "read_json",
    "read_meta",
    "read_parquet",
    "read_survey",
    "to_pandas",
]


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


def read_json(path: Path) -> Any:
    """The content of a JSON file.

    Raises:
        CorruptFileError: If the file is unreadable or not valid JSON.
    """
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CorruptFileError(path, f"not valid JSON ({exc})") from exc


def read_meta(path: Path) -> dict[str, Any]:
    """``meta.json`` of a run folder.

    Raises:
        MissingFileError: If it is missing (the folder is not a run folder).
        CorruptFileError: If it is not a JSON object.
    """
    if not path.is_file():
        raise MissingFileError(path, "missing: not a sari run folder (no meta.json)")
    meta = read_json(path)
    if not isinstance(meta, dict):
        raise CorruptFileError(path, f"expected a JSON object, got {type(meta).__name__}")
    return meta


def read_parquet(path: Path, columns: Sequence[str] | None = None) -> pa.Table:
    """A parquet file, or only some of its columns.

    Raises:
        MissingFileError: If the file is missing.
        CorruptFileError: If it is unreadable or lacks one of ``columns``.
    """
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


def check_footer(path: Path) -> None:
    """Read the parquet footer only: a missing or truncated file fails here, cheaply."""
    if not path.is_file():
        raise MissingFileError(path, "missing: every participant of the trials table has one")
    try:
        pq.read_metadata(path)
    except (OSError, pa.ArrowException) as exc:
        raise CorruptFileError(path, f"not a readable parquet file ({exc})") from exc


def to_pandas(table: pa.Table) -> pd.DataFrame:
    """An arrow table as a data frame (one block per column: fast, no copy)."""
    return table.to_pandas(split_blocks=True)


def read_survey(path: Path) -> pd.DataFrame:
    """``survey.parquet``, or an empty table of its columns when the run has no survey."""
    if not path.exists():
        return pd.DataFrame({c: pd.Series(dtype=_SURVEY_DTYPES[c]) for c in SURVEY_COLUMNS})
    return to_pandas(read_parquet(path, SURVEY_COLUMNS))
