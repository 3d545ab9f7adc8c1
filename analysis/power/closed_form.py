"""Sample sizes the observed effect of each single test would need (closed-form power).

:func:`power_analysis` turns every test of a hypothesis evaluation into one row:
the effect the power computation uses, the participants observed, the
participants needed for the target power, and the power achieved at the observed
size. The computations, by test:

- contrast tests (the plan's decision tests): the one-sample t-test power of
  statsmodels' ``TTestPower`` on the contrast's ``dz = mean / sd``. For a
  pre-specified Wilcoxon test the sample size is divided by the Wilcoxon test's
  asymptotic relative efficiency 3/π (Lehmann), i.e. the rank test with ``n``
  participants counts as a t-test with ``n * 3/π``.
- repeated-measures ANOVA: the noncentral F distribution with Cohen's
  ``f² = ηp² / (1 - ηp²)``; the noncentrality per participant is that of the
  observed F, ``f² (n_obs - 1)(k - 1) / n_obs``, scaled by ``n`` and by the
  Greenhouse-Geisser epsilon when the correction was applied (as are both df).
  With two conditions this equals the two-sided paired t-test power.
- linear mixed model: the slope's z as a per-participant effect ``z / sqrt(n)``
  in the t-test power (the power of a t-test on per-participant slopes).
- anything else: no row value (``n_required`` missing).

``n_required`` is never below the fewest participants the test can decide
with: 3 for any test, and for a Wilcoxon test the ``n`` at which its exact
p-value can fall below α (``1/2^n``); such a number is flagged ``floor``.

A one-sided test whose observed effect points the wrong way, or an effect of
about zero, has no finite sample size: ``n_required`` is missing (``pd.NA``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pandas as pd
import pingouin as pg
from scipy import stats as sps
from statsmodels.stats.power import TTestPower

from analysis.errors import AnalysisError
from analysis.hypotheses import HypothesisResult
from analysis.stats import AnovaDetails, ContrastDetails, TestResult

WILCOXON_ARE = 3.0 / math.pi
N_MIN = 3  # fewest participants any test of analysis.stats accepts
N_MAX = 100_000  # above this, a sample size counts as infinite
_TINY = 1e-6

COLUMNS: tuple[str, ...] = (
    "hypothesis",
    "comparison",
    "test",
    "effect",
    "effect_size",
    "n_observed",
    "n_required",
    "achieved_power",
    "basis",
    "floor",
    "floor_reason",
)

_SM_ALTERNATIVE = {"two-sided": "two-sided", "less": "smaller", "greater": "larger"}


class PowerError(AnalysisError, ValueError):
    """Bad power or alpha."""


def t_power(d: float, n: float, alpha: float, alternative: str) -> float:
    """Power of a one-sample (paired) t-test.

    Args:
        d: Standardized effect ``mean / sd`` (signed).
        n: Participants (may be fractional, e.g. ARE-scaled).
        alpha: Significance level.
        alternative: ``"two-sided"``, ``"less"`` or ``"greater"``.

    Returns:
        The power, NaN for ``n < 2``. Where statsmodels' noncentral t returns NaN
        (a power within rounding of 1, |dz| above about 5.5), the normal
        approximation ``Φ(|d|√n - t_crit)`` of that tail is used instead.
    """
    if n < 2 or not math.isfinite(d):
        return math.nan
    value = float(
        TTestPower().power(
            effect_size=d, nobs=n, alpha=alpha, alternative=_SM_ALTERNATIVE[alternative]
        )
    )
    if math.isfinite(value):
        return value
    sides = 2.0 if alternative == "two-sided" else 1.0
    crit = float(sps.t.ppf(1.0 - alpha / sides, n - 1))
    toward = alternative == "two-sided" or (d < 0) == (alternative == "less")
    nc = abs(d) * math.sqrt(n)
    return float(sps.norm.cdf(nc - crit)) if toward else float(sps.norm.cdf(-nc - crit))


def t_sample_size(d: float, power: float, alpha: float, alternative: str) -> float | None:
    """Participants a one-sample (paired) t-test needs: the smallest integer reaching ``power``.

    A search on the integers (doubling, then bisection), never statsmodels'
    ``solve_power``, which returns NaN for large effects (|dz| above about 5.5).

    Args:
        d: Standardized effect (signed).
        power: Target power.
        alpha: Significance level.
        alternative: ``"two-sided"``, ``"less"`` or ``"greater"``.

    Returns:
        The sample size (at least 2), or None when the effect is about zero, points
        against a one-sided alternative, or needs more than :data:`N_MAX` participants.
    """
    if not math.isfinite(d) or abs(d) < _TINY:
        return None
    if (alternative == "less" and d > 0) or (alternative == "greater" and d < 0):
        return None
    if not t_power(d, N_MAX, alpha, alternative) >= power:
        return None
    lo, hi = 1, 2
    while not t_power(d, hi, alpha, alternative) >= power:
        lo, hi = hi, hi * 2
    while hi - lo > 1:  # power grows with n: bisect on the integers
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if t_power(d, mid, alpha, alternative) >= power else (mid, hi)
    return float(hi)


def wilcoxon_min_n(alpha: float, alternative: str) -> int:
    """Fewest participants at which an exact Wilcoxon signed-rank test can reach ``p < alpha``.

    The smallest exact p-value with ``n`` pairs is ``1/2^n`` one-sided and
    ``2/2^n`` two-sided (every difference of one sign).
    """
    sides = 2.0 if alternative == "two-sided" else 1.0
    n = 1
    while sides / 2.0**n >= alpha:
        n += 1
    return n


def f_power(f2: float, n: float, k: int, n_obs: int, alpha: float, epsilon: float = 1.0) -> float:
    """Power of a one-way repeated-measures F test with the observed effect.

    pingouin's ``power_rm_anova`` computes it: its noncentrality
    ``f²_pg n k ε / (1 - ρ)`` (ρ = 0.5) is set to the observed one by passing
    ``f²_pg = f² (n_obs - 1)(k - 1) / n_obs (1 - ρ) / k`` (as η² = f²_pg / (1 + f²_pg)).

    Args:
        f2: Cohen's f² of the observed test (``ηp² / (1 - ηp²)``).
        n: Participants.
        k: Conditions.
        n_obs: Participants the effect was observed with.
        alpha: Significance level.
        epsilon: Sphericity correction applied to the df and the noncentrality.

    Returns:
        The power, NaN for ``n < 2``.
    """
    if n < 2 or not math.isfinite(f2):
        return math.nan
    corr = 0.5
    per_participant = f2 * (n_obs - 1) * (k - 1) / n_obs
    f2_pg = per_participant * (1.0 - corr) / k
    eta = f2_pg / (1.0 + f2_pg)
    return float(
        pg.power_rm_anova(eta_squared=eta, m=k, n=n, alpha=alpha, corr=corr, epsilon=epsilon)
    )


def _f_sample_size(
    f2: float, power: float, k: int, n_obs: int, alpha: float, epsilon: float
) -> float | None:
    if not math.isfinite(f2) or f2 < _TINY:
        return None
    lo, hi = 2, N_MIN
    while f_power(f2, hi, k, n_obs, alpha, epsilon) < power:
        lo, hi = hi, hi * 2
        if hi > N_MAX:
            return None
    while hi - lo > 1:  # power grows with n: bisect on the integers
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if f_power(f2, mid, k, n_obs, alpha, epsilon) < power else (lo, mid)
    return float(hi)


def _ceil(n: float | None) -> int | None:
    return None if n is None else max(N_MIN, math.ceil(n))


def _floor(row: dict[str, Any], alpha: float, alternative: str, rank: bool) -> dict[str, Any]:
    """Raise ``n_required`` to the fewest participants the test can decide with, and say so."""
    n = row["n_required"]
    if n is None:
        return row
    least, why = N_MIN, f"floor: {N_MIN} is the fewest participants any test accepts"
    if rank:
        k = wilcoxon_min_n(alpha, alternative)
        if k > least:
            least = k
            why = f"floor: an exact Wilcoxon test cannot reach p < {alpha:g} below n = {k}"
    if n <= least:
        row.update(n_required=least, floor=True, floor_reason=why)
    return row


def _contrast_row(test: TestResult, power: float, alpha: float) -> dict[str, Any]:
    details = test.details
    assert isinstance(details, ContrastDetails)
    alternative = test.alternative or "two-sided"
    rank = details.prespecified == "wilcoxon"
    are = WILCOXON_ARE if rank else 1.0
    d = details.mean / details.sd if details.sd > 0 else math.nan
    needed = t_sample_size(d, power, alpha, alternative)
    row = {
        "effect": "dz",
        "effect_size": d,
        "n_required": _ceil(None if needed is None else needed / are),
        "achieved_power": t_power(d, test.n * are, alpha, alternative),
        "basis": "t-test power on the contrast's dz" + (", Wilcoxon ARE 3/π" if rank else ""),
    }
    return _floor(row, alpha, alternative, rank)


def _row(test: TestResult, power: float, alpha_given: float | None) -> dict[str, Any]:
    details, n_obs = test.details, test.n
    alpha = test.alpha if alpha_given is None else alpha_given
    alternative = test.alternative or "two-sided"
    row: dict[str, Any] = {
        "test": test.test,
        "comparison": test.comparison,
        "effect": test.effect,
        "effect_size": test.effect_size,
        "n_observed": n_obs,
        "n_required": None,
        "achieved_power": math.nan,
        "basis": "no power model for this test",
        "floor": False,
        "floor_reason": "",
    }
    if isinstance(details, ContrastDetails):
        row.update(_contrast_row(test, power, alpha))
    elif isinstance(details, AnovaDetails) and test.df:
        k = round(details.df_uncorrected[0]) + 1
        eps = details.epsilon_gg if details.gg_applied else 1.0
        size = test.effect_size
        f2 = size / (1.0 - size) if size < 1.0 else math.inf
        needed = _f_sample_size(f2, power, k, n_obs, alpha, eps)
        row.update(
            n_required=_ceil(needed),
            achieved_power=f_power(f2, n_obs, k, n_obs, alpha, eps),
            basis="noncentral F on f² = ηp²/(1-ηp²)",
        )
    elif test.test == "linear mixed model":
        d = test.statistic / math.sqrt(n_obs)
        needed = t_sample_size(d, power, alpha, alternative)
        row.update(
            effect="z/sqrt(n)",
            effect_size=d,
            n_required=_ceil(needed),
            achieved_power=t_power(d, n_obs, alpha, alternative),
            basis="t-test power on the slope's z per participant",
        )
    return row


def power_analysis(
    results: Sequence[HypothesisResult], *, power: float = 0.8, alpha: float | None = None
) -> pd.DataFrame:
    """Participants each test would need for the target power, given the observed effect.

    Args:
        results: Hypothesis evaluations (see :func:`analysis.hypotheses.evaluate`).
        power: Target power.
        alpha: Significance level of each test (uncorrected); by default each test's own.

    Returns:
        One row per test: ``hypothesis, comparison, test, effect, effect_size,
        n_observed, n_required`` (nullable integer, at least 3; missing when no
        finite size reaches the power), ``achieved_power`` (at ``n_observed``),
        ``basis`` (how the power was computed), ``floor`` (whether ``n_required``
        is the fewest the test can decide with, not an estimate) and
        ``floor_reason``. Single tests only: the power of a hypothesis' whole
        decision rule is :func:`analysis.power.rule_power`.

    Raises:
        PowerError: If ``power`` or ``alpha`` is outside (0, 1).
    """
    if not 0.0 < power < 1.0:
        raise PowerError(f"power_analysis: power must lie in (0, 1), got {power}")
    if alpha is not None and not 0.0 < alpha < 1.0:
        raise PowerError(f"power_analysis: alpha must lie in (0, 1), got {alpha}")
    rows = [
        {"hypothesis": result.hypothesis, **_row(test, power, alpha)}
        for result in results
        for test in result.tests
    ]
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    table["n_required"] = pd.array(
        [pd.NA if v is None or pd.isna(v) else int(v) for v in table["n_required"]],
        dtype="Int64",
    )
    table["achieved_power"] = table["achieved_power"].astype(float)
    table["floor"] = table["floor"].astype(bool)
    return table
