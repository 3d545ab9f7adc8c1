"""A protocol's numbers against the bounds table: refuse what cannot be meant, list what is unusual.

:func:`check_plausible` runs when a protocol is validated (every path: a file,
a mapping, overrides, a sweep's grid point, a recorded run's protocol): every
number must be finite and, where :data:`~study.protocol.bounds.BOUNDS` has its
row, inside the row's plausible range; then the derived quantities
(:func:`_derived`): trials in total under :data:`~study.protocol.bounds.MAX_TRIALS`,
a cruise deflection above the deadband, a cruise speed of at least 2 mm/s.
:func:`unusual` lists the values outside their usual range, and unusual derived
quantities (the hand's cruise speed), as warnings ``sari validate`` and
``sari run`` print.
:func:`check_flag` does the same for one command-line value.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any, Protocol

from study.errors import UsageError
from study.protocol.bounds import BOUNDS, MAX_TRIALS, bound_of
from study.protocol.errors import Problem, format_path


class _Simulated(Protocol):
    """What the derived checks read of the simulated participants."""

    @property
    def count(self) -> int: ...
    @property
    def speed(self) -> float: ...
    @property
    def deadband(self) -> float: ...


class _Participants(Protocol):
    @property
    def simulated(self) -> _Simulated | None: ...


class _Interface(Protocol):
    @property
    def max_speed(self) -> float: ...


class _Checked(Protocol):
    """What the checks read of a protocol.

    The schema's ``Protocol`` has it; the type stays structural so that this
    module, which the schema imports, does not import the schema back.
    """

    @property
    def participants(self) -> _Participants: ...
    @property
    def interface(self) -> _Interface: ...
    @property
    def trials_per_participant(self) -> int: ...
    def model_dump(self, *, mode: str) -> dict[str, Any]: ...


_CRUISE_USUAL = (0.02, 0.5)
"""Usual hand speed while cruising (max_speed times the cruise deflection) [m/s]."""
_CRUISE_MIN = 0.002
"""Slowest hand speed while cruising that can be meant [m/s]: 5 cm in a 25 s trial."""


def numbers(
    data: Any, loc: tuple[str | int, ...] = ()
) -> Iterator[tuple[tuple[str | int, ...], float]]:
    """Every number in plain ``data`` (booleans are not numbers) with its key path."""
    if isinstance(data, dict):
        for key, value in data.items():
            yield from numbers(value, (*loc, str(key)))
    elif isinstance(data, list | tuple):
        for i, value in enumerate(data):
            yield from numbers(value, (*loc, i))
    elif isinstance(data, int | float) and not isinstance(data, bool):
        yield loc, data


def template(loc: tuple[str | int, ...]) -> str:
    """The bounds table's key of a path: list indices as ``[]`` (``phases[].trials_per_task``)."""
    return format_path(["[]" if isinstance(part, int) else part for part in loc]).replace(
        ".[]", "[]"
    )


def _finite(value: float) -> str | None:
    return None if math.isfinite(value) else f"expected a finite number, got {value!r}"


def check_plausible(protocol: _Checked) -> None:
    """Refuse a non-finite number, a value outside its row's range, or a derived quantity.

    Raises:
        Problem: At the offending key path.
    """
    for loc, value in numbers(protocol.model_dump(mode="python")):
        bound = bound_of(template(loc))
        reason = bound.refusal(value) if bound is not None else _finite(value)
        if reason:
            raise Problem(reason, *loc)
    _derived(protocol)


def _derived(protocol: _Checked) -> None:
    sim = protocol.participants.simulated
    if sim is None:
        return
    total = sim.count * protocol.trials_per_participant
    if total > MAX_TRIALS:
        raise Problem(
            f"{sim.count} participants x {protocol.trials_per_participant} trials = {total} "
            f"trials, above the cap of {MAX_TRIALS} trials per run (weeks of computing): "
            "run fewer participants or trials",
            "participants",
            "simulated",
            "count",
        )
    if sim.speed <= sim.deadband:
        raise Problem(
            f"the cruise deflection ({sim.speed:g}) must exceed the deadband "
            f"({sim.deadband:g} full deflection), or the participant's pushes never register",
            "participants",
            "simulated",
            "speed",
        )
    cruise = protocol.interface.max_speed * sim.speed
    if cruise < _CRUISE_MIN:
        raise Problem(
            f"the hand would cruise at {cruise:.3g} m/s (interface.max_speed x speed), below "
            f"{_CRUISE_MIN} m/s: 5 cm in a 25 s trial",
            "participants",
            "simulated",
            "speed",
        )


def unusual(protocol: _Checked) -> list[str]:
    """Warnings: values outside their usual range, and unusual derived quantities."""
    out = []
    for loc, value in numbers(protocol.model_dump(mode="python")):
        bound = bound_of(template(loc))
        remark = bound.remark(value) if bound is not None else None
        if remark:
            out.append(f"{format_path(loc)}: {remark}")
    sim = protocol.participants.simulated
    if sim is not None:
        cruise = protocol.interface.max_speed * sim.speed
        lo, hi = _CRUISE_USUAL
        if not lo <= cruise <= hi:
            out.append(
                f"interface.max_speed x participants.simulated.speed: the hand cruises at "
                f"{cruise:.3g} m/s, unusual (usual: {lo:g} to {hi:g} m/s; a reach is about "
                "0.5 m and a trial times out after 25 s)"
            )
    return out


def check_flag(flag: str, value: float | None, key: str | None = None) -> str | None:
    """Check one command-line value against its row (``key``, default the flag's own).

    Returns:
        A warning if the value is unusual, else None.

    Raises:
        UsageError: ``--flag: reason`` for a value that cannot be meant.
    """
    if value is None:
        return None
    bound = BOUNDS.get(key or flag)
    reason = bound.refusal(value) if bound is not None else _finite(value)
    where = f"{flag} (protocol {key})" if key and key != flag else flag
    if reason:
        raise UsageError(f"{where}: {reason}")
    remark = bound.remark(value) if bound is not None else None
    return f"{where}: {remark}" if remark else None
