"""Trends over time: a linear mixed model, and per-participant least-squares slopes.

A slope is the change of the dependent variable per unit of time. A model
with a random intercept only treats every trial as a replicate and is
anti-conservative when participants learn at different rates; the random-slope
model (``random_slope=True``) or the per-participant slopes
(:func:`participant_slopes`, tested with :func:`analysis.stats.contrast_test`)
are the tests of a trend that a plan can pre-specify.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pandas as pd
import statsmodels.formula.api as smf
from scipy import stats as sps

from analysis.stats.checks import (
    check_alpha,
    check_alternative,
    check_not_constant,
    require_columns,
)
from analysis.stats.details import Interval, TrendDetails
from analysis.stats.errors import (
    MIN_PARTICIPANTS,
    Alternative,
    ConvergenceError,
    InsufficientDataError,
)
from analysis.stats.results import TestResult
from analysis.stats.wording import trend_report, trend_verdict


def mixed_model_trend(
    frame: pd.DataFrame,
    dv: str,
    time: str,
    subject: str,
    *,
    comparison: str,
    alpha: float = 0.05,
    alternative: Alternative = "two-sided",
    measure: str | None = None,
    random_slope: bool = False,
    require_converged: bool = False,
) -> TestResult:
    """Linear mixed model ``dv ~ time`` with a random intercept (and slope) per participant.

    Fitted by REML with statsmodels' ``mixedlm``; the slope's Wald z test is
    the result (one-sided from the normal distribution when asked).

    Args:
        frame: One row per observation (e.g. trial); rows with a missing value are dropped.
        dv: Column of the dependent variable.
        time: Numeric column of the time (trial, repetition, round).
        subject: Column of the participant.
        comparison: What is modelled, in words.
        alpha: Significance level of the verdict; the CI has level ``1 - alpha``.
        alternative: ``"less"`` tests for a falling trend.
        measure: Name of the measure in the verdict; ``dv`` by default.
        random_slope: Also a random slope of ``time`` per participant.
        require_converged: Raise :class:`ConvergenceError` unless the fit converged
            with finite standard errors.

    Returns:
        The slope [dv units per time unit] as effect, its z and p, its CI.

    Raises:
        StatsError: On a missing column or an unknown alternative.
        InsufficientDataError: With fewer than 3 participants or 2 distinct times.
        DegenerateDataError: If the dependent variable does not vary.
        ConvergenceError: If the fit fails numerically (always) or, with
            ``require_converged``, does not converge.
    """
    name = "mixed_model_trend"
    check_alternative(alternative, name)
    check_alpha(alpha, name)
    data, n_rows_dropped = _trend_data(frame, dv, time, subject, name)
    n = int(data["g"].nunique())
    fit, messages = _fit(data, random_slope, name)
    slope, se, z = float(fit.params["t"]), float(fit.bse["t"]), float(fit.tvalues["t"])
    failed = any("converge" in m.lower() or "singular" in m.lower() for m in messages)
    if require_converged and (not fit.converged or failed or not np.isfinite(se)):
        why = messages[0] if messages else "no finite standard error"
        raise ConvergenceError(f"{name}: the fit did not converge ({why})")
    if alternative == "two-sided":
        p = float(fit.pvalues["t"])
    else:
        p = float(sps.norm.cdf(z) if alternative == "less" else sps.norm.sf(z))
    bounds = fit.conf_int(alpha=alpha).loc["t"]
    ci = Interval(float(bounds.iloc[0]), float(bounds.iloc[1]), 1.0 - alpha)
    details = TrendDetails(
        se=se,
        z=z,
        intercept=float(fit.params["Intercept"]),
        group_var=float(np.asarray(fit.cov_re)[0, 0]),
        residual_var=float(fit.scale),
        n_obs=len(data),
        converged=bool(fit.converged),
        n_rows_dropped=n_rows_dropped,
        fit_warnings="; ".join(messages),
    )
    return TestResult(
        test="linear mixed model" + (" (random slope)" if random_slope else ""),
        comparison=comparison,
        statistic=z,
        df=None,
        p=p,
        p_corrected=None,
        effect="slope",
        effect_size=slope,
        n=n,
        verdict=trend_verdict(measure or dv, time, slope, p, alpha, alternative),
        report=trend_report(slope, ci.level, ci.low, ci.high, z, p),
        alpha=alpha,
        alternative=alternative,
        ci=ci,
        details=details,
    )


def _trend_data(
    frame: pd.DataFrame, dv: str, time: str, subject: str, name: str
) -> tuple[pd.DataFrame, int]:
    """The complete rows as ``y``, ``t``, ``g`` (participant), and how many rows were dropped.

    Raises:
        StatsError: On a missing column.
        InsufficientDataError: With too few participants or a single time.
        DegenerateDataError: If ``y`` does not vary.
    """
    require_columns(frame, [dv, time, subject], name)
    data = pd.DataFrame(
        {
            "y": pd.to_numeric(frame[dv], errors="coerce").astype(float),
            "t": pd.to_numeric(frame[time], errors="coerce").astype(float),
            "g": frame[subject].astype(str),
        }
    )
    complete = np.isfinite(data["y"]) & np.isfinite(data["t"])
    data = data[complete].reset_index(drop=True)
    n = int(data["g"].nunique())
    if n < MIN_PARTICIPANTS:
        raise InsufficientDataError(
            f"{name}: {n} participant(s) with data, need at least {MIN_PARTICIPANTS}"
        )
    if data["t"].nunique() < 2:
        raise InsufficientDataError(f"{name}: {time!r} takes a single value; no trend to fit")
    check_not_constant(data["y"].to_numpy(), name, f"value of {dv!r}")
    return data, int((~complete).sum())


def _fit(data: pd.DataFrame, random_slope: bool, name: str) -> tuple[Any, list[str]]:
    """The REML fit of ``y ~ t`` grouped by ``g``, and the first lines of its warnings (sorted).

    Raises:
        ConvergenceError: If the fit fails numerically.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            model = smf.mixedlm(
                "y ~ t", data, groups=data["g"], re_formula="~t" if random_slope else None
            )
            fit = model.fit(reml=True)
        except (np.linalg.LinAlgError, ValueError) as err:
            raise ConvergenceError(f"{name}: the fit failed ({type(err).__name__}: {err})") from err
    return fit, sorted({str(w.message).splitlines()[0] for w in caught})


def participant_slopes(frame: pd.DataFrame, dv: str, time: str, subject: str) -> pd.Series:
    """Each participant's least-squares slope of ``dv`` over ``time`` [dv units per time unit].

    Args:
        frame: One row per observation; rows with a missing value are dropped.
        dv: Column of the dependent variable.
        time: Numeric column of the time.
        subject: Column of the participant.

    Returns:
        One slope per participant with at least two distinct times (the others are
        left out), indexed by participant.

    Raises:
        StatsError: On a missing column.
    """
    require_columns(frame, [dv, time, subject], "participant_slopes")
    y = pd.to_numeric(frame[dv], errors="coerce").astype(float)
    t = pd.to_numeric(frame[time], errors="coerce").astype(float)
    keep = np.isfinite(y) & np.isfinite(t)
    data = pd.DataFrame({"y": y[keep], "t": t[keep], "g": frame.loc[keep, subject].astype(str)})
    slopes = {}
    for who, rows in data.groupby("g", sort=True):
        tc = rows["t"].to_numpy() - rows["t"].mean()
        if np.sum(tc**2) > 0:
            slopes[str(who)] = float(np.sum(tc * rows["y"].to_numpy()) / np.sum(tc**2))
    return pd.Series(slopes, dtype=float)
