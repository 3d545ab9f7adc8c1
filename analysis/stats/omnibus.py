"""The test across more than two conditions: a repeated-measures ANOVA."""

from __future__ import annotations

import pandas as pd
import pingouin as pg

from analysis.stats.checks import (
    DV,
    SUBJECT,
    WITHIN,
    check_alpha,
    check_not_constant,
    long,
    quiet,
    wide,
)
from analysis.stats.details import AnovaDetails, Dropped
from analysis.stats.errors import Correction, StatsError
from analysis.stats.results import TestResult
from analysis.stats.wording import apa_report, levels_text, omnibus_verdict


def _check_varies(table: pd.DataFrame, name: str) -> None:
    residual = table.to_numpy() - table.to_numpy().mean(axis=1, keepdims=True)
    check_not_constant(residual.ravel(), name, "within-participant deviation")


def rm_anova(
    frame: pd.DataFrame,
    dv: str,
    within: str,
    subject: str,
    *,
    comparison: str,
    alpha: float = 0.05,
    correction: Correction = "auto",
    measure: str | None = None,
) -> TestResult:
    """One-way repeated-measures ANOVA with Mauchly's test and Greenhouse-Geisser.

    pingouin's ``rm_anova(correction=True)`` gives the F test, Mauchly's test and
    the Greenhouse-Geisser epsilon in one call.

    Args:
        frame: Long format, one row per participant and condition.
        dv: Column of the dependent variable.
        within: Column of the condition.
        subject: Column of the participant.
        comparison: What is compared, in words.
        alpha: Significance level of the verdict and of Mauchly's test.
        correction: ``"auto"`` applies the Greenhouse-Geisser correction when
            Mauchly's test rejects sphericity, ``"always"`` and ``"never"`` as named;
            the details say what was done.
        measure: Name of the measure in the verdict; ``dv`` by default.

    Returns:
        F with its (possibly corrected) degrees of freedom and p, partial η².

    Raises:
        StatsError: On a missing column, several rows per cell or an unknown correction.
        InsufficientDataError: With fewer than 2 conditions or 3 complete participants.
        DegenerateDataError: If the values do not vary within participants.
    """
    name = "rm_anova"
    check_alpha(alpha, name)
    if correction not in ("auto", "always", "never"):
        raise StatsError(f"{name}: unknown correction {correction!r} (known: auto, always, never)")
    table, dropped = wide(frame, dv, within, subject, name)
    _check_varies(table, name)
    with quiet():
        aov = pg.rm_anova(
            long(table), dv=DV, within=WITHIN, subject=SUBJECT, correction=True, effsize="np2"
        ).iloc[0]
    if table.shape[1] > 2:
        mauchly_w, mauchly_p, eps = float(aov["W_spher"]), float(aov["p_spher"]), float(aov["eps"])
    else:  # two conditions: sphericity holds trivially
        mauchly_w, mauchly_p, eps = 1.0, 1.0, 1.0
    f_value, df1, df2 = float(aov["F"]), float(aov["ddof1"]), float(aov["ddof2"])
    p_unc, np2 = float(aov["p_unc"]), float(aov["np2"])
    p_gg = float(aov["p_GG_corr"]) if "p_GG_corr" in aov.index else p_unc
    violated = table.shape[1] > 2 and mauchly_p < alpha
    apply = correction == "always" or (correction == "auto" and violated)
    df = (df1 * eps, df2 * eps) if apply else (df1, df2)
    p = p_gg if apply else p_unc
    if apply:
        why = "always applied" if correction == "always" else f"Mauchly p < {alpha:g}"
        how = f"Greenhouse-Geisser ({why})"
    else:
        how = "none (sphericity not rejected)" if correction == "auto" else "none (not requested)"
    details = AnovaDetails(
        correction=how,
        gg_applied=apply,
        epsilon_gg=eps,
        mauchly_w=mauchly_w,
        mauchly_p=mauchly_p,
        sphericity=not violated,
        df_uncorrected=(df1, df2),
        p_uncorrected=p_unc,
        p_gg=p_gg,
        means={str(level): float(table[level].mean()) for level in table.columns},
    )
    return TestResult(
        test="repeated-measures ANOVA",
        comparison=comparison,
        statistic=f_value,
        df=df,
        p=p,
        p_corrected=None,
        effect="eta_p2",
        effect_size=np2,
        n=len(table),
        verdict=omnibus_verdict(measure or dv, levels_text(within, table.columns), p, alpha),
        report=apa_report("F", f_value, df, p, "eta_p2", np2),
        alpha=alpha,
        details=details,
        dropped=Dropped(len(dropped), tuple(dropped)),
    )
