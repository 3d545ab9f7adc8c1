"""The scene section of a protocol, resolved to the full layout as plain data, and checked.

An object's placement may give only some of ``x``, ``y``, ``yaw``: the others
keep the default layout's. On load every number is checked against its row of
:data:`~study.protocol.bounds.BOUNDS` and the layout's geometry
(:func:`robot.layout.check_layout`: every object on the table, off the robot's
base, clear of the others); :func:`check_reachable` adds what needs the arm
(every target reachable, none on the way to another), which ``sari validate``
and ``sari run`` run before anything is created.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, fields
from typing import Any

from robot.errors import SceneConfigError
from robot.layout import OBJECTS, Placement, SceneConfig, check_layout
from study.protocol.bounds import bound_of
from study.protocol.errors import Problem, ProtocolError
from study.protocol.plausible import numbers, template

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
            default = asdict(SceneConfig().placement(key))
            data = {**data, key: {**default, **value}}  # a partial placement moves one axis
        elif key == "view" and not isinstance(value, Mapping):
            raise Problem(f"expected a mapping of distance, yaw, pitch, target, got {value!r}", key)
        elif key in ("table_x", "table_y") and not (isinstance(value, list) and len(value) == 2):
            raise Problem(f"expected [low, high] [m], got {value!r}", key)
    try:
        config = SceneConfig.from_mapping(data)
        _check_numbers(config)
        check_layout(config)
    except SceneConfigError as exc:
        where, sep, reason = str(exc).partition(": ")
        if sep and where == "scene":
            raise Problem(reason) from None
        if sep and where.startswith("scene."):
            raise Problem(reason, where.removeprefix("scene.")) from None
        raise Problem(str(exc)) from None
    out: dict[str, Any] = {}
    for key, value in asdict(config).items():
        if key in OBJECTS:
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


def _check_numbers(config: SceneConfig) -> None:
    """Every number a number, finite and inside its bounds (before the geometry is checked)."""
    for key, value in asdict(config).items():
        if key in OBJECTS:
            for axis in _PLACEMENT_KEYS:
                number = value[axis]
                if isinstance(number, bool) or not isinstance(number, int | float):
                    raise Problem(f"expected a number, got {number!r}", key, axis)
    for loc, number in numbers(asdict(config)):
        bound = bound_of(template(("scene", *loc)))
        reason = bound.refusal(number) if bound is not None else None
        if reason:
            raise Problem(reason, *loc)
    for key in ("table_x", "table_y"):
        low, high = getattr(config, key)
        if not low < high:
            raise Problem(f"expected [low, high] with low < high [m], got [{low:g}, {high:g}]", key)


def check_reachable(scene: dict[str, Any], source: str = "") -> None:
    """Load the scene headless once, for the checks that need the arm (about 0.3 s).

    Every target must be reachable with the gripper down, none on the way to another.

    Args:
        scene: A validated protocol's ``scene``.
        source: The protocol's file, for the message.

    Raises:
        ProtocolError: Naming ``scene`` and what is wrong.
    """
    from robot.scene import Scene

    try:
        with Scene(SceneConfig.from_mapping(scene), visuals=False):
            pass
    except SceneConfigError as exc:
        raise ProtocolError(str(exc).removeprefix("scene: "), source=source, path="scene") from None
