"""What the store checks in what it is given: ids, integers, sha256s, tables and row values.

Participant and trial ids follow the rules of :mod:`study.ids`; a participant
is filed under its :data:`~study.ids.PSEUDONYM`.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

import numpy as np
import pandas as pd

from study.ids import is_pseudonym, is_trial_id
from study.store.errors import RecordingError

INT64 = (-(2**63), 2**63 - 1)
"""The range of an integer the store records."""

_SHA256 = re.compile(r"[0-9a-f]{64}")


def check_participant(participant: object) -> str:
    """``participant`` if it is a pseudonym (:func:`study.ids.is_pseudonym`).

    Raises:
        RecordingError: If it is not.
    """
    if not is_pseudonym(participant):
        raise RecordingError(
            f"participant id {participant!r} is not a pseudonym: expected 1-3 capital letters "
            "and 2-4 digits (e.g. P07); never a name or an e-mail"
        )
    return participant


def check_trial_id(trial_id: object) -> str:
    """``trial_id`` if it is a trial id (:func:`study.ids.is_trial_id`).

    Raises:
        RecordingError: If it is not.
    """
    if not is_trial_id(trial_id):
        raise RecordingError(
            f"trial id {trial_id!r} is invalid: expected a letter or digit, then up to "
            "63 letters, digits, '_' or '-'"
        )
    return trial_id


def check_int(value: object, what: str, low: int = INT64[0]) -> int:
    """``value`` as an int if it is an integer (not a bool) in ``[low, 2**63 - 1]``.

    Raises:
        RecordingError: If it is not.
    """
    if isinstance(value, np.integer):
        value = int(value)
    if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= INT64[1]:
        raise RecordingError(f"{what} must be an integer in [{low}, 2**63 - 1], got {value!r}")
    return value


def check_sha(sha: object, what: str) -> str:
    """``sha`` if it is a sha256 as 64 lowercase hex digits.

    Raises:
        RecordingError: If it is not.
    """
    if not isinstance(sha, str) or not _SHA256.fullmatch(sha):
        raise RecordingError(f"{what} must be a sha256 as 64 lowercase hex digits, got {sha!r}")
    return sha


def with_ids(frame: object, ids: Mapping[str, str], what: str) -> pd.DataFrame:
    """``frame`` with a fresh index and the ``ids`` as leading string columns.

    Raises:
        RecordingError: If ``frame`` is not a DataFrame with unique string
            column names, or has an id column with another value.
    """
    if not isinstance(frame, pd.DataFrame):
        raise RecordingError(f"{what} must be a pandas DataFrame, got {type(frame).__name__}")
    names = list(frame.columns)
    if any(not isinstance(name, str) for name in names) or len(set(names)) != len(names):
        raise RecordingError(f"{what} needs unique string column names, got {names}")
    out = frame.reset_index(drop=True)
    for name, value in reversed(list(ids.items())):
        if name in out.columns:
            if not (out[name] == value).all():
                raise RecordingError(f"{what} has a {name!r} column that is not all {value!r}")
            out = out.drop(columns=name)
        out.insert(0, name, pd.Series(value, index=out.index, dtype="str"))
    return out


def scalar(key: str, value: object) -> object:
    """A trial row's value as a plain bool, int, float, str or None.

    Raises:
        RecordingError: For any other type.
    """
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, bool | int | float | str):
        return value
    raise RecordingError(
        f"trial row {key!r} is a {type(value).__name__}; "
        "row values must be bool, int, float, str or None"
    )


def value_kind(value: object) -> str | None:
    """The family a row value belongs to in a table column (None goes with any)."""
    if value is None:
        return None
    if isinstance(value, bool):
        return "bool"
    return "str" if isinstance(value, str) else "number"
