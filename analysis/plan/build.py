"""Frozen dataclasses from nested mappings and back, checked by their types (standard library).

:func:`build` makes a dataclass from a mapping of its fields: a nested dataclass
field is a nested mapping, a ``tuple[float, ...]`` a list, ``X | None`` may be
left out (or null); keys left out take the field's default; the values are
checked against the field's annotation, then the class checks itself in
``__post_init__``. Every :class:`~analysis.plan.model.PlanError` carries the key
path from the mapping's top. A field may live elsewhere than under its own name
(``metadata={"key": ("conditions", "new")}``) or not in the mapping at all
(``metadata={"skip": True}``: the caller passes it). :func:`unbuild` writes a
dataclass back in the same form, leaving out fields that are None.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

from analysis.plan.model import PlanError

T = TypeVar("T")

Path = tuple[str | int, ...]


def _place(f: dataclasses.Field[Any]) -> tuple[str, ...]:
    return tuple(f.metadata.get("key", (f.name,)))


def _fields(cls: type) -> list[dataclasses.Field[Any]]:
    return [f for f in dataclasses.fields(cls) if not f.metadata.get("skip")]


def keys_of(cls: type) -> tuple[str, ...]:
    """The top-level keys a mapping of ``cls`` may hold, in field order."""
    return tuple(dict.fromkeys(_place(f)[0] for f in _fields(cls)))


def mapping_of(value: Any, known: tuple[str, ...], *path: str | int) -> Mapping[str, Any]:
    """``value`` as a mapping whose keys are all ``known``.

    Raises:
        PlanError: For another type or an unknown key, at ``path``.
    """
    if not isinstance(value, Mapping):
        raise PlanError(f"expected a mapping, got a {type(value).__name__}", *path)
    for key in value:
        if key not in known:
            raise PlanError(f"unknown key {key!r} (known: {', '.join(known)})", *path)
    return value


def _required(f: dataclasses.Field[Any]) -> bool:
    return f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING


def build(cls: type[T], data: Any, path: Path = (), **given: Any) -> T:
    """An instance of the dataclass ``cls`` from the mapping ``data``.

    Args:
        cls: A dataclass.
        data: Its fields, nested as :func:`unbuild` writes them. Unknown keys are
            refused.
        path: Key path of ``data`` from the top (for the messages).
        given: Fields passed as they are (those marked ``skip``).

    Raises:
        PlanError: For an unknown or missing key, a value of the wrong type, or
            the class's own check, with the key path.
    """
    data = mapping_of(data, keys_of(cls), *path)
    hints = typing.get_type_hints(cls)
    kwargs = dict(given)
    for f in _fields(cls):
        *groups, key = _place(f)
        node, where = data, path
        for group in groups:
            if group not in node:
                node = {}
                break
            inner = tuple(_place(g)[-1] for g in _fields(cls) if _place(g)[:-1] == (group,))
            node, where = mapping_of(node[group], inner, *where, group), (*where, group)
        if key in node:
            kwargs[f.name] = _value(hints[f.name], node[key], (*where, key))
        elif _required(f):
            raise PlanError(f"missing required key {key!r}", *where)
    try:
        return cls(**kwargs)
    except PlanError as err:
        raise PlanError(err.reason, *path, *err.path) from None


def _value(tp: Any, value: Any, path: Path) -> Any:
    """``value`` checked against the annotation ``tp`` (nested dataclasses built)."""
    args = typing.get_args(tp)
    if isinstance(tp, types.UnionType) or typing.get_origin(tp) is typing.Union:
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _value(inner, value, path)
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        return build(tp, value, path)
    if typing.get_origin(tp) is tuple:
        if not isinstance(value, list | tuple):
            raise PlanError(f"expected a list, got {value!r}", *path)
        return tuple(_value(args[0], v, (*path, i)) for i, v in enumerate(value))
    if tp is str:
        if not isinstance(value, str):
            raise PlanError(f"expected a string, got {value!r}", *path)
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise PlanError(
            f"expected {'an integer' if tp is int else 'a number'}, got {value!r}", *path
        )
    if tp is int:
        if not isinstance(value, int):
            raise PlanError(f"expected an integer, got {value!r}", *path)
        return int(value)
    if not math.isfinite(float(value)):
        raise PlanError(f"expected a finite number, got {value!r}", *path)
    return float(value)


def unbuild(obj: Any) -> dict[str, Any]:
    """The dataclass ``obj`` as the mapping :func:`build` reads (fields that are None left out)."""
    out: dict[str, Any] = {}
    for f in _fields(type(obj)):
        value = getattr(obj, f.name)
        if value is None:
            continue
        *groups, key = _place(f)
        node = out
        for group in groups:
            node = node.setdefault(group, {})
        node[key] = _plain(value)
    return out


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return unbuild(value)
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value
