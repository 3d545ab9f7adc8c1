"""Power of each hypothesis' whole decision rule, by resampling the observed participants.

The decision rule of a hypothesis (every decision test significant after the
plan's correction, all must pass, and the magnitude criterion) has no closed
form power. :func:`rule_power` estimates it by simulation: it resamples the
complete participants of the run with replacement (a seeded
``numpy.random.Generator``) to ``n`` participants, applies the rule
(:mod:`analysis.hypotheses.features`) and counts how often it holds. The
estimate treats the observed participants as the population: with few of them
it is optimistic (their effect is taken as the truth). The required ``n`` is
the smallest ``n`` of the grid whose power reaches the target; it is never
below the plan's ``min_complete`` nor, for a Wilcoxon test, the ``n`` at which
its exact p-value can fall below α; such a number is flagged ``floor``. A
Wilcoxon test runs with its normal approximation (tie-corrected) in the
simulation: resampled participants tie.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats as sps

from analysis.hypotheses import NotEvaluable
from analysis.hypotheses.decision import holm_adjusted
from analysis.hypotheses.features import RuleFeatures, rule_features
from analysis.plan import AnalysisPlan, HypothesisPlan
from analysis.power.closed_form import PowerError, wilcoxon_min_n
from analysis.stats import StatsError

N_GRID: tuple[int, ...] = (3, 4, 5, 6, 7, 8, 9, 10, 12, 14, 16, 18, 20, 25, 30, 40, 50, 60, 80, 100)
"""Participant numbers the simulation tries."""

RULE_COLUMNS: tuple[str, ...] = (
    "hypothesis",
    "rule",
    "n_observed",
    "power_at_observed",
    "n_required",
    "floor",
    "floor_reason",
    "power_curve",
    "basis",
    "observed_power_low",
    "observed_power_high",
)
"""Columns of :func:`rule_power`; ``power_at_observed`` is *observed* power (the observed
effect taken as the truth), ``observed_power_low/high`` its 95 % interval over
participants (:func:`observed_power_interval`)."""

OUTER = 200
"""Outer resamples of :func:`observed_power_interval` (each one a plausible truth)."""

INNER = 200
"""Inner resamples per outer one (the power under that truth)."""


def observed_power_interval(
    f: RuleFeatures, h: HypothesisPlan, n: int, rng: np.random.Generator
) -> tuple[float, float]:
    """95 % interval of observed power at ``n``: a bootstrap of the bootstrap.

    Observed power takes the observed participants as the population; a study of the
    same size could have observed another sample. Each outer resample of the complete
    participants is one such sample, taken as the population of an inner power
    estimate; the 2.5 and 97.5 percentiles of those estimates bound what observed power
    could have read. With 10 participants it is wide: the number is not the true power.
    """
    m = f.contrasts.shape[0]
    values = np.empty(OUTER)
    for b in range(OUTER):
        outer = rng.integers(0, m, size=m)
        sample = RuleFeatures(
            f.contrasts[outer],
            f.alternative,
            None,
            f.names,
            f.note,
            f.claimed_below,
        )
        values[b] = simulate(sample, h, n, INNER, rng)
    low, high = np.percentile(values, [2.5, 97.5])
    return float(low), float(high)


def _p_values(x: np.ndarray, test: str, alternative: str) -> np.ndarray:
    """P of each simulated sample (axis 1: participants) and test (axis 2)."""
    if test == "t":
        n = x.shape[1]
        mean, sd = x.mean(axis=1), x.std(axis=1, ddof=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = mean / (sd / math.sqrt(n))
        if alternative == "less":
            p = sps.t.cdf(t, n - 1)
        elif alternative == "greater":
            p = sps.t.sf(t, n - 1)
        else:
            p = 2.0 * sps.t.sf(np.abs(t), n - 1)
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            p = sps.wilcoxon(x, axis=1, alternative=alternative, method="asymptotic").pvalue
    return np.where(np.isfinite(p), p, 1.0)


def _holds(f: RuleFeatures, h: HypothesisPlan, idx: np.ndarray) -> np.ndarray:
    """Whether the rule holds in each simulated sample (rows of ``idx``)."""
    p = _p_values(f.contrasts[idx], h.test, f.alternative)
    if h.correction == "holm":
        p = holm_adjusted(p)
    ok = np.all(p < h.alpha, axis=1)
    mean = f.contrasts[idx].mean(axis=1)  # the rule is directional, as the verdict's
    ok &= np.all(mean < 0 if f.claimed_below else mean > 0, axis=1)
    if f.magnitude is not None and h.magnitude.min_reduction > 0:
        m = f.magnitude[idx].mean(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            ok &= (1.0 - m[:, 0] / m[:, 1]) >= h.magnitude.min_reduction
    return ok


def simulate(
    f: RuleFeatures, h: HypothesisPlan, n: int, n_sim: int, rng: np.random.Generator
) -> float:
    """Share of ``n_sim`` resamples of ``n`` participants in which the rule holds."""
    idx = rng.integers(0, f.contrasts.shape[0], size=(n_sim, n))
    return float(_holds(f, h, idx).mean())


def _row(f: RuleFeatures, h: HypothesisPlan, power: float, n_sim: int, seed: int) -> dict[str, Any]:
    rng = np.random.default_rng(np.random.SeedSequence([seed, sum(map(ord, h.name))]))
    n_obs = f.contrasts.shape[0]
    least, why = h.min_complete, f"floor: the plan's min_complete ({h.min_complete})"
    if h.test == "wilcoxon":
        k = wilcoxon_min_n(h.alpha, f.alternative)
        if k > least:
            least = k
            why = f"floor: an exact Wilcoxon test cannot reach p < {h.alpha:g} below n = {k}"
    curve, required = [], None
    for n in sorted({n for n in N_GRID if n >= least} | {least}):
        pw = simulate(f, h, n, n_sim, rng)
        curve.append(f"{n}: {pw:.2f}")
        if pw >= power:
            required = n
            break
    basis = (
        f"Monte Carlo, {n_sim} resamples of the {n_obs} complete participants with "
        f"replacement (seed {seed}); the whole rule: {len(f.names)} {h.test} test(s) "
        f"({'; '.join(f.names)}), {h.correction} correction, all must pass"
        + (
            f", magnitude >= {h.magnitude.min_reduction:.0%}"
            if h.magnitude.min_reduction > 0
            else ""
        )
        + ("; " + f.note if f.note else "")
        + "; OBSERVED power: the observed effect taken as true, optimistic with few "
        "participants and not the true power (its interval over participants is "
        "observed_power_low/high; `sari power --simulate` estimates true power)"
    )
    low, high = observed_power_interval(f, h, max(n_obs, 3), rng)
    return {
        "hypothesis": h.name,
        "rule": h.rule,
        "n_observed": n_obs,
        "observed_power_low": low,
        "observed_power_high": high,
        "power_at_observed": simulate(f, h, max(n_obs, 3), n_sim, rng),
        "n_required": required,
        "floor": required == least,
        "floor_reason": why if required == least else "",
        "power_curve": ", ".join(curve),
        "basis": basis
        if required is not None
        else basis + f"; power < {power:g} up to n = {N_GRID[-1]}",
    }


def rule_power(
    trials: pd.DataFrame,
    survey: pd.DataFrame | None,
    plan: AnalysisPlan,
    *,
    power: float = 0.8,
    n_sim: int = 1000,
    seed: int = 0,
) -> pd.DataFrame:
    """Power and required participants of each hypothesis' whole decision rule.

    Args:
        trials: The run's trials table.
        survey: Its survey table, or None.
        plan: The analysis plan.
        power: Target power.
        n_sim: Resamples per participant number.
        seed: Seed of the resampling generator.

    Returns:
        One row per hypothesis (:data:`RULE_COLUMNS`): the simulated power at the
        observed number of complete participants, the smallest ``n`` of
        :data:`N_GRID` reaching ``power`` (missing if none), whether it is a floor
        and why, the power at each ``n`` tried, and how it was computed.

    Raises:
        PowerError: For a target power outside (0, 1) or ``n_sim < 1``.
    """
    if not 0.0 < power < 1.0:
        raise PowerError(f"rule_power: power must lie in (0, 1), got {power}")
    if n_sim < 1:
        raise PowerError(f"rule_power: n_sim must be at least 1, got {n_sim}")
    rows = []
    for h in plan.hypotheses:
        try:
            rows.append(_row(rule_features(trials, survey, h), h, power, n_sim, seed))
        except (NotEvaluable, StatsError) as err:
            rows.append(
                {
                    "hypothesis": h.name,
                    "rule": h.rule,
                    "n_observed": 0,
                    "power_at_observed": math.nan,
                    "n_required": None,
                    "floor": False,
                    "floor_reason": "",
                    "power_curve": "",
                    "basis": f"not simulated: {err}",
                    "observed_power_low": math.nan,
                    "observed_power_high": math.nan,
                }
            )
    table = pd.DataFrame(rows, columns=list(RULE_COLUMNS))
    table["n_required"] = pd.array(
        [pd.NA if v is None or pd.isna(v) else int(v) for v in table["n_required"]], dtype="Int64"
    )
    return table
