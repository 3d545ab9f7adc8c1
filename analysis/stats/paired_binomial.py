"""Two proportions measured on the same units: their difference, its interval and McNemar's test.

A sweep runs every grid point on the same study seeds, so the verdict of study
``k`` at one setting and at another form a pair. Of ``n`` pairs, ``both``
succeed at both settings, ``first`` only at the first, ``second`` only at the
second and ``neither`` at neither. The difference of the two shares is
``(first - second) / n``; only the discordant pairs carry information about it.

- :func:`paired_interval`: Tango's score interval for a difference of paired
  proportions (Statistics in Medicine 17, 1998; recommended for small samples by
  Fagerland, Lydersen and Laake, BMC Medical Research Methodology 13, 2013): the
  differences a score test does not reject, with the nuisance share estimated
  under each. It stays inside [-1, 1] and keeps a width when every pair is
  concordant, where the Wald interval and Newcombe's hybrid one can shrink to a
  point.
- :func:`mcnemar_exact`: McNemar's exact test, the two-sided binomial test of
  ``first`` against ``first + second`` discordant pairs at one half (p = 1 with
  no discordant pair).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy import stats as sps
from scipy.optimize import brentq

from analysis.stats.binomial import BinomialError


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


def _score(counts: PairedCounts, delta: float) -> float:
    """Tango's score statistic of the difference ``delta`` (infinite where its variance is 0)."""
    n, b, c = counts.n, counts.first, counts.second
    w = -b - c + (2 * n - b + c) * delta
    # the constrained maximum likelihood estimate of the "second only" share at delta
    p21 = (math.sqrt(max(w * w + 8 * n * c * delta * (1 - delta), 0.0)) - w) / (4 * n)
    variance = n * (2 * p21 + delta * (1 - delta))
    excess = b - c - n * delta
    if variance <= 0.0:
        return 0.0 if excess == 0 else math.copysign(math.inf, excess)
    return excess / math.sqrt(variance)


def paired_interval(counts: PairedCounts, level: float = 0.95) -> tuple[float, float]:
    """Tango's score interval of :attr:`PairedCounts.difference` at ``level``.

    The differences whose score test does not reject: ``|T(delta)| <= z``. It
    excludes 0 exactly when McNemar's asymptotic test rejects, since ``T(0)`` is
    McNemar's ``(first - second) / sqrt(first + second)``.

    Returns:
        ``(low, high)``, inside [-1, 1] and around the difference.
    """
    if not 0.0 < level < 1.0:
        raise BinomialError(f"level must be in (0, 1), got {level}")
    z = float(sps.norm.ppf(0.5 + level / 2))
    d = counts.difference
    edge = 1.0 - 1e-12

    def bound(limit: float, sign: float) -> float:
        # the score falls from +inf to -inf as delta rises; find where it crosses sign * z
        target = -sign * z
        if (_score(counts, limit) - target) * (_score(counts, d) - target) > 0:
            return math.copysign(1.0, limit)
        return float(brentq(lambda x: _score(counts, x) - target, min(d, limit), max(d, limit)))

    return max(-1.0, bound(-edge, -1.0)), min(1.0, bound(edge, 1.0))


def mcnemar_exact(counts: PairedCounts) -> float:
    """Two-sided exact McNemar p value of equal shares (1.0 without discordant pairs)."""
    discordant = counts.first + counts.second
    if discordant == 0:
        return 1.0
    return float(sps.binomtest(counts.first, discordant, 0.5).pvalue)
