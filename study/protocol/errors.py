"""The protocol's error, and the problem a validator reports below the value it checks."""

from __future__ import annotations

from collections.abc import Sequence

from study.errors import StudyError


class ProtocolError(StudyError):
    """A protocol file or mapping is invalid.

    Attributes:
        source: The file (or ``<dict>``) the protocol came from.
        path: Key path of the offending value, e.g. ``phases[1].tasks[0]``.
        reason: What is wrong, with the valid choices where there are any.
    """

    def __init__(self, reason: str, *, source: str = "", path: str = "") -> None:
        super().__init__(": ".join(part for part in (source, path, reason) if part))
        self.source, self.path, self.reason = source, path, reason


class Problem(StudyError, ValueError):
    """A validation failure at ``path`` below the value being validated.

    A validator raises it inside pydantic; the loader turns it into a
    :class:`ProtocolError` whose path is the value's location plus ``path``.

    Attributes:
        reason: What is wrong.
        path: Keys and indices from the validated value to the offending one.
    """

    def __init__(self, reason: str, *path: str | int) -> None:
        super().__init__(f"{format_path(path)}: {reason}" if path else reason)
        self.reason, self.path = reason, path


def format_path(loc: Sequence[str | int]) -> str:
    """A key path as written in messages: ``phases[1].tasks[0]`` (``[key]`` steps dropped)."""
    out = ""
    for part in loc:
        if part == "[key]":
            continue
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out
