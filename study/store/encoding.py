"""How the store turns tables and objects into bytes: Parquet (zstd), JSON, and their sha256.

Equal frames give equal Parquet bytes (no index, fixed compression), so equal
recordings give equal files.
"""

from __future__ import annotations

import hashlib
import io
import json
from typing import Any, Final

import numpy as np
import pandas as pd

from study.store.errors import RecordingError

PARQUET_COMPRESSION: Final = "zstd"
"""Compression of every Parquet file the store writes."""


def dictionary_columns(frame: pd.DataFrame) -> list[str]:
    """The columns worth a Parquet dictionary: text and categories, not numbers or flags.

    Dictionary encoding pays for the few distinct ids of a string column; on a
    float column of measurements (nearly every value distinct) pyarrow builds a
    dictionary, finds it too large and falls back, which costs about a third of
    a step table's write.
    """
    return [
        str(name)
        for name, dtype in frame.dtypes.items()
        if not (pd.api.types.is_numeric_dtype(dtype) or pd.api.types.is_bool_dtype(dtype))
    ]


def parquet_bytes(frame: pd.DataFrame, what: str) -> bytes:
    """``frame`` as a Parquet file (pyarrow, no index, zstd, dictionaries for text only).

    Args:
        frame: The table.
        what: What the table is, for the error message.

    Raises:
        RecordingError: If the frame cannot be stored as Parquet.
    """
    try:
        return frame.to_parquet(
            None,
            engine="pyarrow",
            index=False,
            compression=PARQUET_COMPRESSION,
            use_dictionary=dictionary_columns(frame),
        )
    except (TypeError, ValueError, NotImplementedError) as exc:  # pyarrow's errors derive these
        raise RecordingError(f"cannot store {what} as Parquet: {exc}") from exc


def through_parquet(frame: pd.DataFrame, what: str) -> pd.DataFrame:
    """``frame`` as it reads back from its Parquet file (e.g. None, not NaN, for a missing bool).

    Raises:
        RecordingError: If the frame cannot be stored as Parquet.
    """
    return pd.read_parquet(io.BytesIO(parquet_bytes(frame, what)))


def _json_default(value: object) -> object:
    if isinstance(value, np.generic | np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON-able")


def json_bytes(obj: Any, what: str) -> bytes:
    """``obj`` as indented UTF-8 JSON with a final newline.

    numpy scalars and arrays become plain values; NaN and infinities are written
    as Python's ``json`` writes and reads them (``NaN``, ``Infinity``).

    Args:
        obj: The value.
        what: What it is, for the error message.

    Raises:
        RecordingError: If ``obj`` is not JSON-able.
    """
    try:
        text = json.dumps(obj, indent=2, ensure_ascii=False, default=_json_default)
    except (TypeError, ValueError) as exc:
        raise RecordingError(f"cannot store {what} as JSON: {exc}") from exc
    return (text + "\n").encode()


def sha256_hex(data: bytes) -> str:
    """The sha256 of ``data`` as 64 lowercase hex digits."""
    return hashlib.sha256(data).hexdigest()
