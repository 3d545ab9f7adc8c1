"""Changing a loaded protocol: :func:`with_overrides` replaces values by dotted path."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from study.protocol.errors import ProtocolError
from study.protocol.loader import parse_protocol
from study.protocol.schema import Protocol


def _child(node: Any, part: str, fail: Callable[[str], ProtocolError]) -> str | int:
    """The key or index that ``part`` names in ``node`` (``fail(reason)`` makes the error)."""
    if isinstance(node, dict):
        if part not in node:
            raise fail(f"unknown key {part!r} (known: {', '.join(map(str, node))})")
        return part
    if isinstance(node, list):
        if part.isdigit() and int(part) < len(node):
            return int(part)
        for i, item in enumerate(node):
            if isinstance(item, dict) and item.get("name") == part:
                return i
        raise fail(f"no item {part!r} (an index 0..{len(node) - 1} or a phase name)")
    if node is None:
        raise fail(f"cannot set {part!r} in a value that is not set (give the whole mapping)")
    raise fail(f"cannot set {part!r} in a {type(node).__name__} value")


def with_overrides(protocol: Protocol, **changes: Any) -> Protocol:
    """A copy of ``protocol`` with some values replaced, validated again.

    Keys are field names or dotted paths; list items by index or by name::

        with_overrides(p, seed=3, **{"participants.simulated.count": 2,
                                      "phases.learn.trials_per_task": 3})

    Raises:
        ProtocolError: For a path that does not exist or an invalid result.
    """
    data = protocol.model_dump(mode="python")
    for dotted, value in changes.items():

        def fail(reason: str, dotted: str = dotted) -> ProtocolError:
            return ProtocolError(reason, source=protocol.source, path=f"override {dotted!r}")

        *parents, last = dotted.split(".")
        node: Any = data
        for part in parents:
            node = node[_child(node, part, fail)]
        if isinstance(node, dict):
            node[last] = value  # a new key is reported by validation
        else:
            node[_child(node, last, fail)] = value
    return parse_protocol(data, f"{protocol.source} (with overrides)")
