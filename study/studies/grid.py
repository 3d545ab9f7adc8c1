"""The grid of a sweep: ``--vary KEY=V1,V2`` options into one override mapping per point.

A key is a dotted path of :func:`study.protocol.with_overrides`
(``participants.simulated.agree_cos``, ``phases.learn.retrain_every``,
``interface.max_speed``...). A bare name of a simulated participant's setting
(a field of :class:`~study.protocol.SimulatedSpec`: ``agree_cos``,
``patience``, ``sigma``...) stands for ``participants.simulated.<name>``.
Values are YAML scalars or flow lists (numbers read as in a protocol:
``5e-2``), separated by commas outside brackets:
``--vary style_pool=[direct],[direct,arc]``. The grid is the product of the
keys' values, the first key varying slowest.

The key ``variation`` takes names of participant variants
(:data:`study.people.variation.VARIANTS`: ``fixed``, ``varied``, ``doubled``,
``practice``, ``fatigue``): a point keeps the name (the tables and figures show
it) and stands for every spread, practice and fatigue setting of the variant
(:func:`point_overrides`).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

import yaml

from study.errors import UsageError
from study.protocol import SimulatedSpec
from study.protocol.loader import yaml_value

SIMULATED = "participants.simulated"
"""Where a bare participant setting's name points."""

VARIATION = "variation"
"""The key of a named participant variant."""


def point_overrides(point: Mapping[str, Any]) -> dict[str, Any]:
    """The protocol overrides of a grid point (a ``variation`` name as its settings).

    A setting the point also names by itself wins over its variant's.
    """
    from study.people.variation import VARIANTS

    out: dict[str, Any] = {}
    if VARIATION in point:
        out.update({f"{SIMULATED}.{k}": v for k, v in VARIANTS[point[VARIATION]].items()})
    out.update({k: v for k, v in point.items() if k != VARIATION})
    return out


def split_values(text: str) -> list[str]:
    """``text`` split at the commas outside brackets (``[a,b],c`` -> ``[a,b]``, ``c``)."""
    parts, depth, current = [], 0, ""
    for char in text:
        if char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        if char == "," and depth == 0:
            parts.append(current)
            current = ""
        else:
            current += char
    parts.append(current)
    return [p.strip() for p in parts]


def full_key(key: str) -> str:
    """The dotted override path of ``key`` (a bare participant setting gets its section)."""
    if "." not in key and key in SimulatedSpec.model_fields and key != "count":
        return f"{SIMULATED}.{key}"
    return key


def parse_vary(option: str) -> tuple[str, list[Any]]:
    """One ``KEY=V1,V2,...`` option as its full key and its values.

    Raises:
        UsageError: For no ``=``, an empty key, no value, a value that is not
            YAML, or a value given twice.
    """
    key, sep, text = option.partition("=")
    key = key.strip()
    if not sep or not key:
        raise UsageError(f"--vary {option!r}: expected KEY=V1,V2,... (e.g. agree_cos=0.7,0.8)")
    if key in ("count", f"{SIMULATED}.count"):
        raise UsageError(f"--vary {option!r}: the participants are set by --n, not varied")
    values: list[Any] = []
    for raw in split_values(text):
        if not raw:
            raise UsageError(f"--vary {option!r}: an empty value")
        try:
            value = yaml_value(raw)
        except yaml.YAMLError as exc:
            raise UsageError(f"--vary {option!r}: {raw!r} is not a YAML value ({exc})") from None
        if value in values:
            raise UsageError(f"--vary {option!r}: the value {raw!r} is given twice")
        if key == VARIATION:
            from study.people.variation import VARIANTS

            if value not in VARIANTS:
                raise UsageError(
                    f"--vary {option!r}: {raw!r} is no participant variant "
                    f"(known: {', '.join(VARIANTS)})"
                )
        values.append(value)
    return full_key(key), values


def expand_grid(options: Sequence[str]) -> list[dict[str, Any]]:
    """The overrides of every grid point of ``--vary`` ``options`` (first key slowest).

    Raises:
        UsageError: For no option, a malformed one (:func:`parse_vary`) or a key
            varied twice.
    """
    if not options:
        raise UsageError("a sweep needs at least one --vary KEY=V1,V2")
    axes: dict[str, list[Any]] = {}
    for option in options:
        key, values = parse_vary(option)
        if key in axes:
            raise UsageError(f"--vary: {key!r} is varied twice")
        axes[key] = values
    keys = list(axes)
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*axes.values())]
