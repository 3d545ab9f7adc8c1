"""The scene section of a protocol, resolved to the full layout as plain data."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, fields
from typing import Any

from robot.errors import SceneConfigError
from robot.layout import OBJECTS, Placement, SceneConfig
from study.protocol.errors import Problem

_PLACEMENT_KEYS = tuple(f.name for f in fields(Placement))


def resolve_scene(data: dict[str, Any]) -> dict[str, Any]:
    """The full scene config as plain data, after :meth:`SceneConfig.from_mapping`.

    Args:
        data: The protocol's ``scene`` keys.

    Returns:
        Every key of :class:`SceneConfig`, placements as ``{x, y, yaw}`` [m, rad], the
        participant's camera as ``{distance, yaw, pitch, target}`` [m, deg].

    Raises:
        Problem: For a malformed key, naming it below ``scene``.
    """
    for key, value in data.items():
        if key in OBJECTS:
            if not isinstance(value, Mapping):
                raise Problem(f"expected a mapping of x, y (and yaw), got {value!r}", key)
            for axis in value:
                if axis not in _PLACEMENT_KEYS:
                    known = ", ".join(_PLACEMENT_KEYS)
                    raise Problem(f"unknown key {axis!r} (known: {known})", key)
        elif key == "view" and not isinstance(value, Mapping):
            raise Problem(f"expected a mapping of distance, yaw, pitch, target, got {value!r}", key)
        elif key in ("table_x", "table_y") and not (isinstance(value, list) and len(value) == 2):
            raise Problem(f"expected [low, high] [m], got {value!r}", key)
    try:
        config = SceneConfig.from_mapping(data)
    except SceneConfigError as exc:
        where, sep, reason = str(exc).partition(": ")
        if sep and where.startswith("scene."):
            raise Problem(reason, where.removeprefix("scene.")) from None
        raise Problem(str(exc)) from None
    out: dict[str, Any] = {}
    for key, value in asdict(config).items():
        if key in OBJECTS:
            for axis in _PLACEMENT_KEYS:
                number = value[axis]
                if isinstance(number, bool) or not isinstance(number, int | float):
                    raise Problem(f"expected a number, got {number!r}", key, axis)
            out[key] = {axis: float(value[axis]) for axis in _PLACEMENT_KEYS}
        elif key == "view":
            out[key] = {
                name: [float(v) for v in number] if isinstance(number, tuple) else float(number)
                for name, number in value.items()
            }
        elif isinstance(value, tuple):
            out[key] = [float(v) for v in value]
        else:
            out[key] = float(value)
    return out
