"""How every claim of the simulations is decided: a paired t-test and its 95 % CI over seeds.

A claim compares two measurements made on the same evaluation seeds (or one
against a fixed value). It *holds* when the one-sided test rejects the null at
alpha = 0.025, which is the same as the two-sided 95 % confidence interval of
the mean difference lying entirely on the claimed side of the null (the margin
for a non-inferiority claim). Each claim is reported as
``{holds, estimate, ci, test, p, n, null}``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np

ALPHA = 0.025
"""One-sided level of every claim (the two-sided 95 % CI excludes the null)."""

Side = Literal["less", "greater"]


def paired(
    a: Sequence[float], b: Sequence[float], side: Side, margin: float = 0.0
) -> dict[str, Any]:
    """Whether ``mean(a - b)`` is below (``less``) or above (``greater``) ``margin``.

    Args:
        a: One value per seed.
        b: The paired values, same seeds in the same order.
        side: The claimed side of the difference.
        margin: The null value of the difference (non-inferiority: a positive
            margin with ``less``).

    Returns:
        The claim's record (see the module docstring).
    """
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"paired: need two equal 1-D samples, got {x.shape} and {y.shape}")
    return against(x - y, side, margin, test="paired t-test")


def against(
    values: Sequence[float], side: Side, null: float, test: str = "one-sample t-test"
) -> dict[str, Any]:
    """Whether the mean of ``values`` is below or above ``null`` (t-test, 95 % CI)."""
    from scipy import stats

    d = np.asarray(values, dtype=float)
    d = d[np.isfinite(d)]
    n = len(d)
    if n < 2:
        return {
            "holds": False,
            "estimate": float(d.mean()) if n else None,
            "ci": [None, None],
            "test": f"{test} (needs two seeds or more)",
            "p": None,
            "n": n,
            "null": null,
        }
    estimate = float(d.mean())
    sd = float(d.std(ddof=1))
    se = sd / np.sqrt(n)
    half = float(stats.t.ppf(1 - ALPHA, n - 1)) * se
    ci = [estimate - half, estimate + half]
    if se == 0.0:
        p = 0.0 if (estimate < null if side == "less" else estimate > null) else 1.0
    else:
        t = (estimate - null) / se
        p = float(stats.t.cdf(t, n - 1) if side == "less" else stats.t.sf(t, n - 1))
    return {
        "holds": bool(p < ALPHA),
        "estimate": estimate,
        "ci": ci,
        "test": f"{test}, one-sided ({side} than {null:g}), alpha {ALPHA}",
        "p": p,
        "n": n,
        "null": null,
    }


def all_of(parts: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """A claim that holds when every part holds (intersection-union: no correction needed)."""
    holds = bool(parts) and all(bool(p["holds"]) for p in parts.values())
    ps = [p["p"] for p in parts.values()]
    worst = None if not ps or any(p is None for p in ps) else max(float(p) for p in ps)
    return {
        "holds": holds,
        "estimate": {k: p["estimate"] for k, p in parts.items()},
        "ci": {k: p["ci"] for k, p in parts.items()},
        "test": "every part holds (intersection-union test; p is the largest part's)",
        "p": worst,
        "n": min((int(p["n"]) for p in parts.values()), default=0),
    }


def auc(seen: np.ndarray, unseen: np.ndarray) -> float:
    """Chance a seen step scores above an unseen one (ties count half)."""
    from scipy import stats

    s, u = np.asarray(seen, float).ravel(), np.asarray(unseen, float).ravel()
    if len(s) == 0 or len(u) == 0:
        return float("nan")
    ranks = stats.rankdata(np.concatenate([s, u]))
    return float((ranks[: len(s)].sum() - len(s) * (len(s) + 1) / 2) / (len(s) * len(u)))


def roc(seen: np.ndarray, unseen: np.ndarray, points: int = 21) -> dict[str, list[float]]:
    """The ROC curve at ``points`` thresholds: share of seen and of unseen steps trusted."""
    s, u = np.asarray(seen, float).ravel(), np.asarray(unseen, float).ravel()
    both = np.concatenate([s, u])
    thresholds = np.quantile(both, np.linspace(0, 1, points)) if len(both) else np.array([])
    return {
        "threshold": thresholds.tolist(),
        "seen_trusted": [float((s > t).mean()) for t in thresholds],
        "unseen_trusted": [float((u > t).mean()) for t in thresholds],
    }
