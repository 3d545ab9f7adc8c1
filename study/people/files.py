"""Calibration files: writing, reading and checking them, and the twin a file describes.

A calibration file is the JSON document ``sari calibrate`` writes
(``study.calibrate.fit.calibrate``); protocols read it (calibrated participants).
:func:`read_calibration` refuses a missing or unreadable file, another format,
and a ``config`` the participant model rejects, naming the file and the key.
:func:`twin_config` is the simulated twin of the calibrated person: the fitted
values, except that a parameter the data could not identify keeps the value of
the config it is given (the protocol's), not a guess.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

from study.errors import StudyError
from study.people.config import SimulatedConfig

FORMAT = "sari-calibration/1"
"""The ``format`` of a calibration document."""

_FIELDS = {f.name for f in fields(SimulatedConfig)}


class CalibrationFileError(StudyError):
    """A calibration file is missing or invalid.

    Attributes:
        path: The file.
        key: The offending key ('' for the whole file).
        reason: What is wrong.
    """

    def __init__(self, path: str | Path, reason: str, key: str = "") -> None:
        where = f"{path}: {key}" if key else str(path)
        super().__init__(f"{where}: {reason}")
        self.path, self.key, self.reason = str(path), key, reason


def _plain(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "item"):  # numpy scalars
        return _plain(value.item())
    return value


def write_calibration(doc: dict[str, Any], path: str | Path) -> Path:
    """Write a calibration document as JSON (non-finite numbers as null)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(_plain(doc), indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return out


def read_calibration(path: str | Path) -> dict[str, Any]:
    """Read and check a calibration file.

    Raises:
        CalibrationFileError: Naming the file (and key) for a missing or
            unreadable file, invalid JSON, another format or an invalid config.
    """
    file = Path(path)
    try:
        doc = json.loads(file.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CalibrationFileError(file, "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CalibrationFileError(file, f"cannot read the file ({exc})") from None
    except json.JSONDecodeError as exc:
        raise CalibrationFileError(file, f"invalid JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise CalibrationFileError(file, "expected a JSON object")
    if doc.get("format") != FORMAT:
        raise CalibrationFileError(
            file, f"expected {FORMAT!r}, got {doc.get('format')!r}", "format"
        )
    for key in ("participant", "config", "parameters"):
        if key not in doc:
            raise CalibrationFileError(file, "missing required key", key)
    config = doc["config"]
    if not isinstance(config, dict):
        raise CalibrationFileError(file, "expected an object", "config")
    unknown = sorted(set(config) - _FIELDS)
    if unknown:
        raise CalibrationFileError(file, f"unknown parameters {unknown}", "config")
    try:
        SimulatedConfig(**config)
    except (StudyError, TypeError) as exc:
        raise CalibrationFileError(file, str(exc), "config") from None
    params = doc["parameters"]
    if not isinstance(params, dict) or any(
        not isinstance(p, dict) or "identifiable" not in p for p in params.values()
    ):
        raise CalibrationFileError(file, "expected an estimate per parameter", "parameters")
    return doc


def identified(doc: dict[str, Any]) -> dict[str, float]:
    """The parameters the calibration identified, with their values."""
    return {
        name: float(p["value"])
        for name, p in doc["parameters"].items()
        if p.get("identifiable") and name in _FIELDS
    }


def twin_config(doc: dict[str, Any], base: SimulatedConfig) -> SimulatedConfig:
    """The calibrated person's simulated twin.

    Args:
        doc: A calibration document (:func:`read_calibration`).
        base: Where the values of parameters not identified (and not fitted) come from.

    Returns:
        ``base`` with the identified parameters and the fitted styles; ``probe_max``
        is raised to ``probe_after`` if a kept value would fall below it.
    """
    values: dict[str, Any] = dict(identified(doc))
    values["probe_max"] = max(
        values.get("probe_max", base.probe_max), values.get("probe_after", base.probe_after)
    )
    styles = {str(k): str(v) for k, v in dict(doc.get("styles", {})).items()}
    values["styles"] = {**dict(base.styles), **styles}
    return replace(base, **values)
