"""Power from simulated studies: the share of studies whose verdict is "supported".

``sari power --simulate`` and ``sari sweep`` run whole simulated studies and
analyse each one with the protocol's registered plan. Each analysed study
gives one *record* (a mapping): ``point`` (the grid point of a sweep, 0 for a
power run), ``study`` (its index), ``n`` (participants analysed), ``seed`` (the
study's run seed) and ``verdicts`` (hypothesis -> one of
:data:`analysis.hypotheses.VERDICTS`).

:func:`verdict_table` counts the verdicts of every (point, n, hypothesis) and
estimates P(verdict = supported) with a binomial confidence interval
(:mod:`analysis.stats.binomial`). "Not evaluable" and "not evidence" count as
not supported: the estimate is the power of the whole decision procedure.
:func:`smallest_n` gives, per point and hypothesis, the smallest n of the grid
from which on the estimate reaches the target at every larger n of the grid
too (a dip further up means the curve has not settled, so the smaller n is not
given), and the same rule on the interval's lower bound (a conservative n).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import pandas as pd

from analysis.errors import AnalysisError
from analysis.hypotheses import VERDICTS
from analysis.stats.binomial import proportion_interval

COUNT_COLUMNS: tuple[str, ...] = tuple(v.replace(" ", "_") for v in VERDICTS)
"""One count column per verdict: ``supported``, ``not_supported``, ``not_evaluable``..."""

TABLE_COLUMNS: tuple[str, ...] = (
    "point",
    "n",
    "hypothesis",
    "studies",
    *COUNT_COLUMNS,
    "p_supported",
    "ci_low",
    "ci_high",
)
"""Columns of :func:`verdict_table` (a sweep adds one column per varied key after ``point``)."""

SMALLEST_COLUMNS: tuple[str, ...] = ("point", "hypothesis", "n_max", "n_target", "n_target_low")
"""Columns of :func:`smallest_n` (plus the varied keys of a sweep)."""


class SimulatedPowerError(AnalysisError, ValueError):
    """Records of simulated studies that cannot be tabulated."""


def _check(record: Mapping[str, Any]) -> tuple[int, int, int, Mapping[str, str]]:
    try:
        point, study, n = int(record["point"]), int(record["study"]), int(record["n"])
        verdicts = record["verdicts"]
    except (KeyError, TypeError, ValueError) as exc:
        raise SimulatedPowerError(
            f"a record needs integer point, study, n and a verdicts mapping, got {record!r}"
        ) from exc
    for name, verdict in verdicts.items():
        if verdict not in VERDICTS:
            raise SimulatedPowerError(
                f"study {study} at n = {n}: unknown verdict {verdict!r} of {name} "
                f"(known: {', '.join(VERDICTS)})"
            )
    return point, study, n, verdicts


def verdict_table(
    records: Iterable[Mapping[str, Any]],
    *,
    labels: Mapping[int, Mapping[str, str]] | None = None,
    level: float = 0.95,
    method: str = "wilson",
) -> pd.DataFrame:
    """Verdict counts and P(supported) with its interval, per point, n and hypothesis.

    Args:
        records: One per analysed (point, study, n), see the module docstring.
        labels: The varied keys of each point and their values in words (a sweep);
            they become columns after ``point``.
        level: Confidence level of the interval.
        method: ``wilson`` or ``clopper-pearson``.

    Returns:
        :data:`TABLE_COLUMNS` (plus the label columns), sorted by point, n and the
        hypotheses' order of first appearance.

    Raises:
        SimulatedPowerError: For no records, a malformed record, an unknown
            verdict, or a (point, study, n) recorded twice.
    """
    counts: dict[tuple[int, int, str], dict[str, int]] = {}
    seen: set[tuple[int, int, int]] = set()
    order: list[str] = []
    for record in records:
        point, study, n, verdicts = _check(record)
        if (point, study, n) in seen:
            raise SimulatedPowerError(f"study {study} of point {point} at n = {n} recorded twice")
        seen.add((point, study, n))
        for name, verdict in verdicts.items():
            if name not in order:
                order.append(name)
            cell = counts.setdefault((point, n, name), dict.fromkeys(COUNT_COLUMNS, 0))
            cell[verdict.replace(" ", "_")] += 1
    if not counts:
        raise SimulatedPowerError("no analysed studies to tabulate")
    label_keys = list(dict.fromkeys(k for m in (labels or {}).values() for k in m))
    rows = []
    for (point, n, name), cell in counts.items():
        total = sum(cell.values())
        low, high = proportion_interval(cell["supported"], total, level, method)
        rows.append(
            {
                "point": point,
                **{k: (labels or {}).get(point, {}).get(k, "") for k in label_keys},
                "n": n,
                "hypothesis": name,
                "studies": total,
                **cell,
                "p_supported": cell["supported"] / total,
                "ci_low": low,
                "ci_high": high,
            }
        )
    table = pd.DataFrame(rows)
    table["_h"] = table["hypothesis"].map(order.index)
    table = table.sort_values(["point", "n", "_h"]).drop(columns="_h").reset_index(drop=True)
    return table[["point", *label_keys, *TABLE_COLUMNS[1:]]]


def first_settled(ns: Sequence[int], values: Sequence[float], target: float) -> int | None:
    """The smallest ``n`` from which on every value (in ``n`` order) is at least ``target``.

    Args:
        ns: Participant numbers, increasing.
        values: The value at each ``n``.
        target: The threshold.

    Returns:
        That ``n``, or None when the value at the largest ``n`` is below ``target``.
    """
    found: int | None = None
    for n, value in zip(reversed(list(ns)), reversed(list(values)), strict=True):
        if value < target:
            break
        found = int(n)
    return found


def smallest_n(table: pd.DataFrame, target: float = 0.8) -> pd.DataFrame:
    """Per point and hypothesis: the smallest n reaching ``target`` power (see the module).

    Args:
        table: A :func:`verdict_table`.
        target: The power wanted, in (0, 1].

    Returns:
        :data:`SMALLEST_COLUMNS` (plus the label columns): ``n_target`` from the
        estimate, ``n_target_low`` from the interval's lower bound; None where the
        grid's largest n (``n_max``) does not reach it.

    Raises:
        SimulatedPowerError: For a target outside (0, 1].
    """
    if not 0.0 < target <= 1.0:
        raise SimulatedPowerError(f"target power must be in (0, 1], got {target}")
    extra = [c for c in table.columns if c not in TABLE_COLUMNS]
    rows = []
    for (point, name), group in table.groupby(["point", "hypothesis"], sort=False):
        group = group.sort_values("n")
        ns = group["n"].tolist()
        rows.append(
            {
                "point": point,
                **{k: group[k].iloc[0] for k in extra},
                "hypothesis": name,
                "n_max": int(max(ns)),
                "n_target": first_settled(ns, group["p_supported"].tolist(), target),
                "n_target_low": first_settled(ns, group["ci_low"].tolist(), target),
            }
        )
    out = pd.DataFrame(rows, columns=["point", *extra, *SMALLEST_COLUMNS[1:]])
    for column in ("n_target", "n_target_low"):  # an int or None, never a float NaN
        out[column] = pd.Series([row[column] for row in rows], dtype=object)
    return out
