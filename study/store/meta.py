"""``meta.json``: what a run is (the caller's meta), its protocol's sha256, format and versions.

The store adds four keys to the caller's meta (:data:`RESERVED_META`): the
run-folder :data:`FORMAT_VERSION`, the creation time (UTC, seconds), the
protocol's sha256, and the versions of python, numpy, torch, pybullet and
sari (read from the installed distributions, without importing them). It also
records the ``code_revision`` (:func:`study.store.provenance.code_revision`: the
checkout's commit and whether it had local changes, ``None`` for an installed
package); older runs lack that key, so reading does not require it.
"""

from __future__ import annotations

import importlib.metadata
import json
import platform
from collections.abc import Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from study.store.checks import check_sha
from study.store.errors import RecordingError
from study.store.provenance import code_revision

FORMAT_VERSION = 1
"""Version of the run-folder layout written by this package."""

RESERVED_META = ("format_version", "created", "protocol_sha256", "versions")
"""Keys of ``meta.json`` the store writes and requires on reading."""

WRITTEN_META = (*RESERVED_META, "code_revision")
"""Every key the store writes (the caller's meta may not set them)."""

_DISTRIBUTIONS = (
    ("numpy", "numpy"),
    ("torch", "torch"),
    ("pybullet", "pybullet"),
    ("sari", "sari-study"),
)


def versions() -> dict[str, str | None]:
    """Versions of python and the installed numpy, torch, pybullet and sari (None: missing)."""
    out: dict[str, str | None] = {"python": platform.python_version()}
    for key, dist in _DISTRIBUTIONS:
        try:
            out[key] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[key] = None
    return out


def check_meta(meta: object) -> None:
    """Refuse a caller's meta that is not a string-keyed mapping or sets a reserved key.

    Raises:
        RecordingError: Naming the problem.
    """
    if not isinstance(meta, Mapping) or any(not isinstance(k, str) for k in meta):
        raise RecordingError("meta must be a mapping with string keys")
    clash = [key for key in WRITTEN_META if key in meta]
    if clash:
        raise RecordingError(f"meta may not set {clash}: the store writes those keys")


def new_meta(meta: Mapping[str, Any], protocol_sha: str) -> dict[str, Any]:
    """The content of a new run's ``meta.json``: the reserved keys, then ``meta`` as given."""
    return {
        "format_version": FORMAT_VERSION,
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "protocol_sha256": protocol_sha,
        "versions": versions(),
        "code_revision": code_revision(),
        **meta,
    }


def read_meta(path: Path) -> dict[str, Any]:
    """Read and check a run's ``meta.json``.

    Raises:
        RecordingError: If it is missing, unreadable, not JSON, lacks a reserved
            key, has another format version, or an invalid protocol sha256.
    """
    try:
        meta = json.loads(path.read_bytes().decode())
    except FileNotFoundError:
        raise RecordingError(f"missing {path}: {path.parent} does not hold a run") from None
    except OSError as exc:
        raise RecordingError(f"cannot read {path}: {exc}") from exc
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RecordingError(f"corrupt {path}: {exc}") from exc
    if not isinstance(meta, dict) or any(key not in meta for key in RESERVED_META):
        raise RecordingError(f"corrupt {path}: expected an object with keys {RESERVED_META}")
    version = meta["format_version"]
    if version != FORMAT_VERSION:
        raise RecordingError(
            f"{path}: format version {version!r} is not supported (this store reads "
            f"{FORMAT_VERSION})"
        )
    try:
        check_sha(meta["protocol_sha256"], "protocol_sha256")
    except RecordingError as exc:
        raise RecordingError(f"corrupt {path}: {exc}") from exc
    return meta
