"""Success as a co-primary criterion: the assisted success rate no worse than its comparator's.

Effort alone can reward an assistant that fails: a failed trial stops at the
timeout (or an abort), so its effort is censored, at least what was recorded.
Every rule therefore counts failed trials twice, as the plan states: their effort
enters the participant means as recorded (censored at the end of the trial), and
the success rates must pass a non-inferiority criterion.

The criterion: over the kept trials of the cells, the difference of success rates
``p_new - p_ref`` has a lower bound above ``-margin``. The bound is Newcombe's
hybrid score interval (his method 10) from the two Wilson intervals at level
``1 - 2α`` (one-sided α): ``d - sqrt((p_new - l_new)² + (u_ref - p_ref)²)``. Trials
are pooled over participants, so the interval ignores that trials of one person are
alike; with the rates near 1 that the paper's tasks give, it is the conservative
side that matters (a few failures widen it).
"""

from __future__ import annotations

import math
from typing import Any

import pandas as pd

from analysis.plan import HypothesisPlan, PlanError
from analysis.stats.binomial import wilson_interval


def success_counts(rows: pd.DataFrame) -> tuple[int, int]:
    """(successes, trials with a success value) of ``rows``."""
    if "success" not in rows:
        return 0, 0
    values = pd.to_numeric(rows["success"], errors="coerce").dropna()
    return int((values > 0.5).sum()), int(values.size)


def newcombe_lower(k1: int, n1: int, k2: int, n2: int, level: float) -> float:
    """Lower bound of ``p1 - p2`` by Newcombe's hybrid score (Wilson) interval."""
    p1, p2 = k1 / n1, k2 / n2
    l1, _ = wilson_interval(k1, n1, level)
    _, u2 = wilson_interval(k2, n2, level)
    return (p1 - p2) - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2)


def success_check(
    h: HypothesisPlan, new: pd.DataFrame, ref: pd.DataFrame, labels: tuple[str, str]
) -> dict[str, Any]:
    """The success criterion of ``h`` between the kept trials ``new`` and ``ref``.

    A cell without a recorded success fails the check (nothing fails open).
    """
    success = h.success
    if success is None:
        raise PlanError(f"{h.name} registers no success criterion")
    level = 1.0 - 2.0 * h.alpha
    k1, n1 = success_counts(new)
    k2, n2 = success_counts(ref)
    criterion = (
        f"success: {labels[0]} ({k1}/{n1}) no worse than {labels[1]} ({k2}/{n2}) by "
        f"{success.margin:.0%}, lower {level:.0%} bound of the difference"
    )
    if n1 == 0 or n2 == 0:
        value, met = math.nan, False
    else:
        value = newcombe_lower(k1, n1, k2, n2, level)
        met = value > -success.margin
    return {
        "criterion": criterion,
        "value": value,
        "required": -success.margin,
        "met": bool(met),
        "reason": success.reason,
    }
