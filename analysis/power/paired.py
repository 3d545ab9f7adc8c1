"""How power moves between the points of a sweep, measured on the studies they share.

Every point of a sweep runs the same study seeds (the same simulated people and
trial noise), so a study's verdict at one point and at the reference point form
a pair (:mod:`analysis.stats.paired_binomial`). :func:`paired_table` gives, per
point, n and hypothesis, the difference of P(supported) from the reference's on
the studies both have, Tango's 95 % score interval of it and McNemar's exact p,
Holm-corrected over the table's comparisons. This is sharper than comparing two
points' own intervals: a setting that flips few verdicts is seen as doing so.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import pandas as pd
from statsmodels.stats.multitest import multipletests

from analysis.power.simulated import SimulatedPowerError
from analysis.stats.paired_binomial import PairedCounts, mcnemar_exact, paired_interval

PAIRED_COLUMNS: tuple[str, ...] = (
    "point",
    "reference",
    "n",
    "hypothesis",
    "studies",
    "both",
    "only_point",
    "only_reference",
    "neither",
    "difference",
    "ci_low",
    "ci_high",
    "p",
    "p_holm",
)
"""Columns of :func:`paired_table`."""


def paired_table(
    records: Iterable[Mapping[str, Any]], reference: int, level: float = 0.95
) -> pd.DataFrame:
    """Each point's P(supported) against the reference point's, study by study.

    Args:
        records: Records of a sweep (see :mod:`analysis.power.simulated`); a
            study counts for a comparison where both points have it at that n.
        reference: The point the others are compared with.
        level: Confidence level of the intervals.

    Returns:
        :data:`PAIRED_COLUMNS`, one row per other point, n and hypothesis;
        ``difference`` is the point's share minus the reference's.

    Raises:
        SimulatedPowerError: If the reference point has no records.
    """
    supported: dict[tuple[int, int, str], dict[int, bool]] = {}
    order: list[str] = []
    for r in records:
        point, study, n = int(r["point"]), int(r["study"]), int(r["n"])
        for name, verdict in r["verdicts"].items():
            if name not in order:
                order.append(name)
            supported.setdefault((point, n, name), {})[study] = verdict == "supported"
    if not any(key[0] == reference for key in supported):
        raise SimulatedPowerError(f"the reference point {reference} has no records")
    rows = []
    for (point, n, name), mine in sorted(supported.items()):
        theirs = supported.get((reference, n, name))
        if point == reference or theirs is None:
            continue
        shared = sorted(set(mine) & set(theirs))
        if not shared:
            continue
        pairs = [(mine[s], theirs[s]) for s in shared]
        counts = PairedCounts(
            both=sum(a and b for a, b in pairs),
            first=sum(a and not b for a, b in pairs),
            second=sum(b and not a for a, b in pairs),
            neither=sum(not (a or b) for a, b in pairs),
        )
        low, high = paired_interval(counts, level)
        rows.append(
            {
                "point": point,
                "reference": reference,
                "n": n,
                "hypothesis": name,
                "studies": counts.n,
                "both": counts.both,
                "only_point": counts.first,
                "only_reference": counts.second,
                "neither": counts.neither,
                "difference": counts.difference,
                "ci_low": low,
                "ci_high": high,
                "p": mcnemar_exact(counts),
            }
        )
    table = pd.DataFrame(rows, columns=[c for c in PAIRED_COLUMNS if c != "p_holm"])
    table["p_holm"] = multipletests(table["p"], method="holm")[1] if len(table) else []
    table["_h"] = table["hypothesis"].map(order.index)
    table = table.sort_values(["point", "n", "_h"]).drop(columns="_h").reset_index(drop=True)
    return table[list(PAIRED_COLUMNS)]
