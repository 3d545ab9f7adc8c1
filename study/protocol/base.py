"""The base of every protocol model: frozen, strict, and unknown keys named with the known ones."""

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
