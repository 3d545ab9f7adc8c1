"""Atomic files: a crash leaves either the old or the new file, never a mix.

Every file is written to a temp file beside its target (``.<name>.<pid>-<n>.tmp``),
flushed, fsynced and renamed over it; then the folder is fsynced so the rename
is durable. A temp file left by a killed process is recognized by
:data:`TMP_SUFFIX` and a leading dot.
"""

from __future__ import annotations

import itertools
import os
from pathlib import Path
from typing import Any

import pandas as pd

from study.store.encoding import json_bytes, parquet_bytes
from study.store.errors import RecordingError

TMP_SUFFIX = ".tmp"
"""Suffix of the temp file of a write in progress (its name also starts with a dot)."""

_tmp_counter = itertools.count()


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Replace ``path`` with ``data`` so that a crash leaves either the old or the new file.

    The bytes go to a temp file in the same folder, which is flushed, fsynced and
    renamed over ``path``; then the folder is fsynced so the rename is durable.

    Args:
        path: Target file; its folder must exist.
        data: The whole new content.

    Raises:
        RecordingError: If any step fails; the old file is then intact and the
            temp file removed.
    """
    path = Path(path)
    tmp, fd = _create_temp(path)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise RecordingError(f"cannot write {path}: {exc}") from exc
        raise
    fsync_dir(path.parent)


def atomic_write_parquet(path: Path, frame: pd.DataFrame) -> None:
    """Write ``frame`` as Parquet (no index, zstd) atomically; equal frames give equal bytes.

    Raises:
        RecordingError: If the frame cannot be stored as Parquet or the write fails.
    """
    atomic_write_bytes(path, parquet_bytes(frame, str(path)))


def atomic_write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as indented JSON atomically.

    numpy scalars and arrays become plain values; NaN and infinities are written
    as Python's ``json`` writes and reads them (``NaN``, ``Infinity``).

    Raises:
        RecordingError: If ``obj`` is not JSON-able or the write fails.
    """
    atomic_write_bytes(path, json_bytes(obj, str(path)))


def _create_temp(path: Path) -> tuple[Path, int]:
    """A new temp file beside ``path`` (open for writing, mode from the umask)."""
    while True:
        tmp = path.with_name(f".{path.name}.{os.getpid()}-{next(_tmp_counter)}{TMP_SUFFIX}")
        try:
            return tmp, os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:  # left by a killed process that had our pid
            continue
        except OSError as exc:
            raise RecordingError(f"cannot write {path}: {exc}") from exc


def fsync_dir(folder: Path) -> None:
    """Make the entries of ``folder`` (a rename, a new file) durable.

    Raises:
        RecordingError: If the folder cannot be opened or synced.
    """
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as exc:
        raise RecordingError(f"cannot sync folder {folder}: {exc}") from exc


def is_temp_file(path: Path) -> bool:
    """Whether ``path`` is the temp file of an (interrupted) atomic write."""
    return path.name.startswith(".") and path.name.endswith(TMP_SUFFIX)
