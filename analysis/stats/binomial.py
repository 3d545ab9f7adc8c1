"""Confidence intervals of a binomial proportion: the share of simulated studies with a verdict.

Two intervals of ``k`` successes in ``n`` trials at a ``level`` (0.95: 95 %):

- Wilson's score interval (:func:`wilson_interval`): the set of proportions ``p``
  whose score test ``|k/n - p| / sqrt(p (1 - p) / n)`` does not reject at the
  level; closed form, close to nominal coverage even for a handful of studies,
  never outside [0, 1]. The default of the simulated power tables.
- Clopper-Pearson's exact interval (:func:`clopper_pearson_interval`): from the
  beta quantiles; at least nominal coverage, wider.

:func:`proportion_interval` picks one by name (:data:`METHODS`).
"""

from __future__ import annotations

import math

from scipy import stats as sps

from analysis.errors import AnalysisError

METHODS: tuple[str, ...] = ("wilson", "clopper-pearson")
"""Names of the intervals :func:`proportion_interval` computes."""


class BinomialError(AnalysisError, ValueError):
    """Counts or a level a binomial interval cannot be computed from."""


def _check(k: int, n: int, level: float) -> None:
    if n < 1:
        raise BinomialError(f"a proportion needs n >= 1 trials, got n = {n}")
    if not 0 <= k <= n:
        raise BinomialError(f"successes must be in 0..n = {n}, got k = {k}")
    if not 0.0 < level < 1.0:
        raise BinomialError(f"level must be in (0, 1), got {level}")


def wilson_interval(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Wilson's score interval of ``k`` successes in ``n`` trials.

    Args:
        k: Successes.
        n: Trials (>= 1).
        level: Confidence level in (0, 1).

    Returns:
        ``(low, high)``, both in [0, 1].

    Raises:
        BinomialError: For ``n < 1``, ``k`` outside 0..n or a level outside (0, 1).
    """
    _check(k, n, level)
    z = float(sps.norm.ppf(0.5 + level / 2.0))
    p = k / n
    z2n = z * z / n
    centre = (p + z2n / 2.0) / (1.0 + z2n)
    half = z / (1.0 + z2n) * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n))
    low = 0.0 if k == 0 else max(0.0, centre - half)
    high = 1.0 if k == n else min(1.0, centre + half)
    return low, high


def clopper_pearson_interval(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Clopper-Pearson's exact interval of ``k`` successes in ``n`` trials.

    Args:
        k: Successes.
        n: Trials (>= 1).
        level: Confidence level in (0, 1).

    Returns:
        ``(low, high)``; ``low`` is 0 for ``k = 0`` and ``high`` is 1 for ``k = n``.

    Raises:
        BinomialError: For ``n < 1``, ``k`` outside 0..n or a level outside (0, 1).
    """
    _check(k, n, level)
    tail = (1.0 - level) / 2.0
    low = 0.0 if k == 0 else float(sps.beta.ppf(tail, k, n - k + 1))
    high = 1.0 if k == n else float(sps.beta.ppf(1.0 - tail, k + 1, n - k))
    return low, high


def proportion_interval(
    k: int, n: int, level: float = 0.95, method: str = "wilson"
) -> tuple[float, float]:
    """The interval named ``method`` (one of :data:`METHODS`) of ``k`` successes in ``n``.

    Raises:
        BinomialError: For an unknown method or invalid counts.
    """
    if method == "wilson":
        return wilson_interval(k, n, level)
    if method == "clopper-pearson":
        return clopper_pearson_interval(k, n, level)
    raise BinomialError(f"unknown interval {method!r} (known: {', '.join(METHODS)})")
