"""The base of every protocol model: frozen, strict, finite, bounded, unknown keys named.

A model whose fields have rows in the bounds table (:mod:`study.protocol.bounds`)
says where they sit (:attr:`StrictModel.bounds_prefix`); its numbers are then
checked against their rows before any other check of the model, so a value that
cannot be meant is told with its bound and unit, not through a check it upsets.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

from pydantic import (
    BaseModel,
    ConfigDict,
    SerializerFunctionWrapHandler,
    model_serializer,
    model_validator,
)

from study.protocol.bounds import bound_of
from study.protocol.errors import Problem


class StrictModel(BaseModel):
    """Frozen, strict, numbers finite, and unknown keys are named with the known ones."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)

    omitted_when_default: ClassVar[tuple[str, ...]] = ()
    """Fields left out of a dump while they hold their default: keys added after runs
    were recorded, so that the resolved protocol (and its sha256) of a protocol that
    does not use them is what it was before they existed."""

    @model_serializer(mode="wrap")
    def _omit_defaults(self, handler: SerializerFunctionWrapHandler) -> Any:
        data = handler(self)
        for key in self.omitted_when_default:
            default = type(self).model_fields[key].get_default(call_default_factory=True)
            if isinstance(data, dict) and key in data and getattr(self, key) == default:
                del data[key]
        return data

    bounds_prefix: ClassVar[str | None] = None
    """Key path of this model's fields in the bounds table (``participants.simulated.``);
    None: its numbers are only checked finite."""

    @model_validator(mode="before")
    @classmethod
    def _within_bounds(cls, data: Any) -> Any:
        if cls.bounds_prefix is None or not isinstance(data, Mapping):
            return data
        for key, value in data.items():
            if isinstance(value, bool) or not isinstance(value, int | float):
                continue  # not a number: the field's type check tells
            row = bound_of(f"{cls.bounds_prefix}{key}")
            reason = row.refusal(value) if row is not None else None
            if reason:
                raise Problem(reason, str(key))
        return data

    @model_validator(mode="before")
    @classmethod
    def _known_keys_only(cls, data: Any) -> Any:
        if isinstance(data, Mapping):
            for key in data:
                if key not in cls.model_fields:
                    raise Problem(f"unknown key {key!r} (known: {', '.join(cls.model_fields)})")
        return data


def first_duplicate(values: Sequence[Any]) -> int | None:
    """Index of the first value seen before, if any."""
    seen: set[Any] = set()
    for i, value in enumerate(values):
        if value in seen:
            return i
        seen.add(value)
    return None
