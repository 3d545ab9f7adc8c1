"""One fitted parameter: its value, interval, how it was found, and whether the data tell it."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any


@dataclass(frozen=True)
class Estimate:
    """A parameter's estimate.

    Attributes:
        name: The :class:`~study.people.config.SimulatedConfig` field.
        value: The estimate (for a parameter the data cannot identify: the
            value the participant model keeps, not a guess from the data).
        low: Lower end of the 95 % interval.
        high: Upper end of the 95 % interval.
        method: How it was estimated (``profile``, ``wald``, ``replay-bootstrap``...).
        identifiable: Whether the data pin it down (see the method's rule).
        note: Why it is not identifiable, or what the interval means.
    """

    name: str
    value: float
    low: float
    high: float
    method: str
    identifiable: bool
    note: str = ""

    def covers(self, truth: float) -> bool:
        """Whether ``truth`` lies in the interval."""
        return self.low <= truth <= self.high

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready mapping."""
        return {
            k: (float(v) if isinstance(v, float | int) and k != "identifiable" else v)
            for k, v in asdict(self).items()
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Estimate:
        """The estimate written by :meth:`to_dict`."""
        return cls(
            name=str(data["name"]),
            value=float(data["value"]),
            low=float(data["low"]),
            high=float(data["high"]),
            method=str(data["method"]),
            identifiable=bool(data["identifiable"]),
            note=str(data.get("note", "")),
        )
