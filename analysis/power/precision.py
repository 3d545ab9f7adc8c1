"""Power studies sized by their own precision: when a point has run enough studies.

``sari power --simulate --precision H`` adds studies to every grid point and
participant number ``n`` (a *cell*) in rounds of a fixed size, until every
hypothesis' interval of P(supported) at that cell is at most ``+-H``, or a cap
is reached. The interval is the verdict table's (Wilson 95 % by default,
:func:`analysis.stats.binomial.proportion_interval`); its *half-width* is half
its width, ``(high - low) / 2`` (Wilson's interval is not symmetric about the
estimate, so this is the honest "+-" of it).

The rule is checked only at the ends of rounds (:func:`round_ends`: ``batch``,
``2 batch``, ... and the cap), and only on the complete prefix of studies
``0 .. m - 1``: a cell stops at the first round end ``m`` where the widest
half-width over its hypotheses is at most ``H`` (``precision``), or at the cap
(``cap``). Which studies a cell counts therefore depends only on the studies'
verdicts, never on the order they finished in, the number of workers, or
where a run was stopped and resumed (:func:`stopping`).

Each cell stops on its own: the studies of a point are run with the largest
``n`` still open, and analysed at the open ``n`` only.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from analysis.power.simulated import SimulatedPowerError
from analysis.stats.binomial import proportion_interval

Cell = tuple[int, int]
"""(point, n)."""

REASONS: tuple[str, ...] = ("precision", "cap", "")
"""Why a cell stopped: its intervals are narrow enough, it reached the cap, or it is still open."""


def half_width(supported: int, studies: int, level: float = 0.95, method: str = "wilson") -> float:
    """Half the width of the interval of ``supported`` of ``studies`` (its "+-")."""
    low, high = proportion_interval(supported, studies, level, method)
    return (high - low) / 2.0


def round_ends(batch: int, cap: int) -> list[int]:
    """The study counts at which the rule is checked: every ``batch`` studies, and the cap."""
    if batch < 1 or cap < 1:
        raise SimulatedPowerError(f"rounds need batch >= 1 and cap >= 1, got {batch}, {cap}")
    return [*range(batch, cap, batch), cap]


@dataclass(frozen=True)
class Stop:
    """Where a cell stands.

    Attributes:
        studies: The studies it counts: the round end it stopped at, or (still
            open) the last round end whose studies are all journaled (0: none).
        reason: One of :data:`REASONS`.
        widest: The widest half-width over its hypotheses at ``studies`` (1.0 at 0 studies).
        next_end: The round end it needs next (= ``studies`` once stopped).
    """

    studies: int
    reason: str
    widest: float
    next_end: int


def widest_half_width(
    verdicts: Iterable[Mapping[str, str]], level: float = 0.95, method: str = "wilson"
) -> float:
    """The widest half-width over the hypotheses of these studies' verdicts (1.0 for none)."""
    rows = list(verdicts)
    names = list(dict.fromkeys(name for row in rows for name in row))
    if not rows or not names:
        return 1.0
    return max(
        half_width(sum(row.get(name) == "supported" for row in rows), len(rows), level, method)
        for name in names
    )


def _by_cell(records: Iterable[Mapping[str, Any]]) -> dict[Cell, dict[int, Mapping[str, str]]]:
    """Each cell's verdicts by study index."""
    out: dict[Cell, dict[int, Mapping[str, str]]] = {}
    for record in records:
        cell = (int(record["point"]), int(record["n"]))
        out.setdefault(cell, {})[int(record["study"])] = record["verdicts"]
    return out


def stopping(
    records: Iterable[Mapping[str, Any]],
    cells: Iterable[Cell],
    *,
    precision: float,
    batch: int,
    cap: int,
    level: float = 0.95,
    method: str = "wilson",
) -> dict[Cell, Stop]:
    """Each cell's :class:`Stop` from the journaled records (see the module).

    Args:
        records: Records of :mod:`analysis.power.simulated` (``point``, ``study``,
            ``n``, ``verdicts``), any order.
        cells: The (point, n) to decide.
        precision: The largest half-width allowed, in (0, 0.5].
        batch: Studies per round.
        cap: The most studies a cell runs.
        level: Confidence level of the interval.
        method: ``wilson`` or ``clopper-pearson``.

    Raises:
        SimulatedPowerError: For a precision outside (0, 0.5] or bad round sizes.
    """
    if not 0.0 < precision <= 0.5:
        raise SimulatedPowerError(f"precision must be in (0, 0.5], got {precision}")
    ends = round_ends(batch, cap)
    by_cell = _by_cell(records)
    out: dict[Cell, Stop] = {}
    for cell in cells:
        studies = by_cell.get(cell, {})
        done, widest = 0, 1.0
        for end in ends:  # the last end is the cap, where every cell stops
            if any(k not in studies for k in range(done, end)):
                out[cell] = Stop(done, "", widest, end)
                break
            done = end
            widest = widest_half_width((studies[k] for k in range(end)), level, method)
            if widest <= precision or end == cap:
                out[cell] = Stop(end, "precision" if widest <= precision else "cap", widest, end)
                break
    return out


def counted(records: Iterable[Mapping[str, Any]], stops: Mapping[Cell, Stop]) -> list[Any]:
    """The records each cell counts (its studies below :attr:`Stop.studies`), in the given order."""
    return [
        r
        for r in records
        if (cell := (int(r["point"]), int(r["n"]))) in stops
        and int(r["study"]) < stops[cell].studies
    ]


def with_prefixes(
    records: Iterable[Mapping[str, Any]],
    stops: Mapping[Cell, Stop],
    level: float = 0.95,
    method: str = "wilson",
) -> dict[Cell, Stop]:
    """The stops with each open cell counting its whole prefix of studies, round end or not.

    For a report of a run still going (or stopped for time): an open cell's
    studies ``0 .. K-1`` with none missing are a sample of fixed size ``K``
    whatever their verdicts, so they estimate P(supported) as well as a round
    end does; the stopping rule itself never reads this. Stopped cells keep
    their stop.
    """
    present = _by_cell(records)
    out = dict(stops)
    for cell, stop in stops.items():
        if stop.reason:
            continue
        studies = present.get(cell, {})
        k = stop.studies
        while k in studies:
            k += 1
        widest = widest_half_width((studies[i] for i in range(k)), level, method)
        out[cell] = Stop(k, "", widest, stop.next_end)
    return out
