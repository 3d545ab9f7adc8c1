"""Two proportions measured on the same units: their difference, its interval and McNemar's test.

A sweep runs every grid point on the same study seeds, so the verdict of study
``k`` at one setting and at another form a pair. Of ``n`` pairs, ``both``
succeed at both settings, ``first`` only at the first, ``second`` only at the
second and ``neither`` at neither. The difference of the two shares is
``(first - second) / n``; only the discordant pairs carry information about it.

- :func:`paired_interval`: Newcombe's hybrid score interval for a difference of
  paired proportions (his method 10, Statistics in Medicine 17, 1998): each
  margin's Wilson interval, combined with the phi correlation of the 2 x 2 table.
  It stays inside [-1, 1] and, unlike the Wald interval, does not collapse to a
  point when every pair is concordant.
- :func:`mcnemar_exact`: McNemar's exact test, the two-sided binomial test of
  ``first`` against ``first + second`` discordant pairs at one half (p = 1 with
  no discordant pair).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy import stats as sps

from analysis.stats.binomial import BinomialError, wilson_interval


@dataclass(frozen=True)
class PairedCounts:
    """A 2 x 2 table of paired successes.

    Attributes:
        both: Pairs that succeed at both settings.
        first: Pairs that succeed only at the first.
        second: Pairs that succeed only at the second.
        neither: Pairs that succeed at neither.
    """

    both: int
    first: int
    second: int
    neither: int

    def __post_init__(self) -> None:
        """Refuse negative, fractional or all-zero counts."""
        cells = (self.both, self.first, self.second, self.neither)
        if any(int(c) != c or c < 0 for c in cells):
            raise BinomialError(f"paired counts must be integers >= 0, got {cells}")
        if sum(cells) < 1:
            raise BinomialError("paired counts need at least one pair")

    @property
    def n(self) -> int:
        """Pairs."""
        return self.both + self.first + self.second + self.neither

    @property
    def difference(self) -> float:
        """Share succeeding at the first setting minus the share at the second."""
        return (self.first - self.second) / self.n


def _phi(c: PairedCounts) -> float:
    """The phi correlation of the table (0 where a margin is empty or full)."""
    rows = (c.both + c.first) * (c.second + c.neither)
    cols = (c.both + c.second) * (c.first + c.neither)
    if rows == 0 or cols == 0:
        return 0.0
    return (c.both * c.neither - c.first * c.second) / math.sqrt(rows * cols)


def paired_interval(counts: PairedCounts, level: float = 0.95) -> tuple[float, float]:
    """Newcombe's interval of :attr:`PairedCounts.difference` at ``level``.

    Returns:
        ``(low, high)``, inside [-1, 1] and around the difference.
    """
    n = counts.n
    k1, k2 = counts.both + counts.first, counts.both + counts.second
    p1, p2 = k1 / n, k2 / n
    l1, u1 = wilson_interval(k1, n, level)
    l2, u2 = wilson_interval(k2, n, level)
    phi = _phi(counts)
    below = (p1 - l1) ** 2 - 2 * phi * (p1 - l1) * (u2 - p2) + (u2 - p2) ** 2
    above = (u1 - p1) ** 2 - 2 * phi * (u1 - p1) * (p2 - l2) + (p2 - l2) ** 2
    d = p1 - p2
    return max(-1.0, d - math.sqrt(max(below, 0.0))), min(1.0, d + math.sqrt(max(above, 0.0)))


def mcnemar_exact(counts: PairedCounts) -> float:
    """Two-sided exact McNemar p value of equal shares (1.0 without discordant pairs)."""
    discordant = counts.first + counts.second
    if discordant == 0:
        return 1.0
    return float(sps.binomtest(counts.first, discordant, 0.5).pvalue)
