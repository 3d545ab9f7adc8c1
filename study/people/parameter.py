"""One numeric parameter of the simulated participant: its default, its bounds, its ranges.

A :class:`Parameter` is one row of :data:`study.people.table.PARAMETERS`. Every
place that needs a participant parameter reads its row: the participant config
(default and check), the protocol schema (the field's default and constraints),
the protocol's plausible bounds (refused and warned ranges), the calibration
fitter (search range), the calibrated population (clip range) and the parameter
recovery (draw range).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Interval:
    """A range of numbers, each end closed or open (infinite ends: no bound there).

    Attributes:
        low: Smallest value (``-inf``: none).
        high: Largest value (``inf``: none).
        low_open: ``low`` itself is outside too.
        high_open: ``high`` itself is outside too.
    """

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False

    def holds(self, value: float) -> bool:
        """Whether ``value`` lies inside."""
        if math.isfinite(self.low) and not (
            value > self.low if self.low_open else value >= self.low
        ):
            return False
        if math.isfinite(self.high):
            return value < self.high if self.high_open else value <= self.high
        return True

    def constraints(self) -> dict[str, Any]:
        """The interval as pydantic ``Field`` constraints (``ge``, ``gt``, ``le``, ``lt``)."""
        out: dict[str, Any] = {}
        if math.isfinite(self.low):
            out["gt" if self.low_open else "ge"] = self.low
        if math.isfinite(self.high):
            out["lt" if self.high_open else "le"] = self.high
        return out


ANY = Interval()
"""No bound: every (finite) number."""


def closed(low: float, high: float = math.inf) -> Interval:
    """``[low, high]`` (``high`` infinite: ``>= low``)."""
    return Interval(low, high)


@dataclass(frozen=True)
class Parameter:
    """One numeric parameter of :class:`~study.people.config.SimulatedConfig`.

    Attributes:
        name: The config field and protocol key (``participants.simulated.<name>``).
        default: Its value when a protocol does not name it.
        unit: Unit, as written in messages (``s``, ``full deflection``...).
        meaning: What it is, in one line.
        why: The reason for the default.
        valid: Values the model accepts (the config's check, the schema's constraints).
        plausible: Values a protocol may give; outside, refused with this range and
            the unit (:mod:`study.protocol.bounds`).
        usual: Values that need no warning.
        plausible_why: What the plausible range rests on (in the messages).
        group: ``motor``, ``rule``, ``style``, ``trust``, ``spread`` or ``course``.
        search: Range the calibration fitter searches (None: not searched).
        clip: Range a calibrated population's draws are clipped to (None: the
            search range, or no clipping).
        draw: Range the parameter recovery draws true values from, uniformly
            (None: the search range, or not drawn).
    """

    name: str
    default: float
    unit: str
    meaning: str
    why: str
    valid: Interval
    plausible: Interval
    usual: tuple[float, float]
    plausible_why: str
    group: str
    search: tuple[float, float] | None = None
    clip: tuple[float, float] | None = None
    draw: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        """The default must be valid and plausible, the ranges inside the valid values."""
        if not (self.valid.holds(self.default) and self.plausible.holds(self.default)):
            raise ValueError(f"{self.name}: default {self.default} outside its bounds")
        for what in ("search", "clip", "draw"):
            lo_hi = getattr(self, what)
            if lo_hi is not None and not (lo_hi[0] <= lo_hi[1] and self.valid.holds(lo_hi[0])):
                raise ValueError(f"{self.name}: {what} range {lo_hi} is not a valid range")

    @property
    def clip_range(self) -> tuple[float, float]:
        """What a population draw is clipped to (the search range if no clip is given)."""
        return self.clip or self.search or (-math.inf, math.inf)

    @property
    def draw_range(self) -> tuple[float, float] | None:
        """What the recovery draws the truth from (the search range if no draw is given)."""
        return self.draw or self.search
