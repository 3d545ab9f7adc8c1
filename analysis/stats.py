"""Statistical tests of the user study, one :class:`TestResult` per test (DESIGN §10).

Every function takes either paired arrays (one value per participant and
condition, aligned by position) or a long-format table (one row per participant
and condition) and returns a :class:`TestResult`: the statistic, its degrees of
freedom, the p-value, an effect size, a verdict in words and the APA-style
string a paper prints. The tests themselves come from `pingouin` and
`statsmodels`; this module chooses between them, validates the input and words
the result.

Missing values: a participant with a missing value in any condition is dropped
from the test (listwise), and the number dropped is stated in ``extra``. A test
needs at least :data:`MIN_PARTICIPANTS` complete participants.

Sign conventions: differences are ``a - b``; the rank-biserial correlation is
positive when ``a`` tends to exceed ``b``; a mixed-model slope is the change of
the dependent variable per unit of time.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
import pandas as pd
import pingouin as pg
import statsmodels.formula.api as smf
from scipy import stats as sps
from statsmodels.stats.multitest import multipletests

from analysis.errors import AnalysisError

Alternative = Literal["two-sided", "less", "greater"]
Correction = Literal["auto", "always", "never"]

MIN_PARTICIPANTS = 3
ALTERNATIVES: tuple[str, ...] = ("two-sided", "less", "greater")

# Internal column names of long-format tables (unlikely to collide with condition levels).
_DV, _WITHIN, _SUBJECT = "__dv__", "__within__", "__subject__"

# How each effect size is printed in a report, and whether it is bounded by 1 (no leading zero).
_EFFECT_SYMBOLS: dict[str, tuple[str, bool]] = {
    "dz": ("dz", False),
    "hedges_g": ("g", False),
    "eta_p2": ("ηp²", True),
    "r_rb": ("r", True),
    "kendall_w": ("W", True),
    "slope": ("b", False),
}


class StatsError(AnalysisError, ValueError):
    """Data or arguments a test cannot use (wrong shape, unknown column, bad option)."""


class InsufficientDataError(StatsError):
    """Fewer complete participants (or conditions) than the test needs."""


class DegenerateDataError(StatsError):
    """The data leave the test undefined, e.g. every paired difference is the same."""


@dataclass(frozen=True)
class TestResult:
    """The outcome of one statistical test.

    Attributes:
        test: Name of the test, e.g. ``"paired t-test"`` or ``"Friedman"``.
        comparison: What was compared, in words.
        statistic: Test statistic (t, W, F, χ², z).
        df: Degrees of freedom, ``(df,)`` for t and χ², ``(df1, df2)`` for F
            (Greenhouse-Geisser corrected when the correction was applied), None for
            rank and z statistics.
        p: p-value of the test (one-sided when the test is).
        p_corrected: Holm-corrected p-value within the test's family, None until
            :func:`holm` ran.
        effect: Name of the effect size (``"dz"``, ``"eta_p2"``, ``"r_rb"``...).
        effect_size: Value of the effect size.
        n: Number of participants in the test (complete pairs).
        verdict: One sentence in words.
        report: The result as a paper prints it (APA style).
        extra: Further numbers: the other test's result, normality and sphericity
            checks, margins, confidence bounds, dropped participants.
    """

    __test__ = False  # not a pytest test class, despite its name

    test: str
    comparison: str
    statistic: float
    df: tuple[float, ...] | None
    p: float
    p_corrected: float | None
    effect: str
    effect_size: float
    n: int
    verdict: str
    report: str
    extra: Mapping[str, float | str | bool] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Store plain Python numbers and a private copy of ``extra``."""
        object.__setattr__(self, "statistic", float(self.statistic))
        object.__setattr__(self, "p", float(self.p))
        object.__setattr__(self, "effect_size", float(self.effect_size))
        object.__setattr__(self, "n", int(self.n))
        if self.df is not None:
            object.__setattr__(self, "df", tuple(float(d) for d in self.df))
        if self.p_corrected is not None:
            object.__setattr__(self, "p_corrected", float(self.p_corrected))
        object.__setattr__(self, "extra", dict(self.extra))

    def significant(self, alpha: float | None = None) -> bool:
        """Whether the test rejects its null hypothesis.

        Args:
            alpha: Significance level; by default the one the test ran with.

        Returns:
            True if the Holm-corrected p-value (the raw one before :func:`holm`)
            is below ``alpha``.
        """
        level = float(self.extra.get("alpha", 0.05)) if alpha is None else alpha
        p = self.p if self.p_corrected is None else self.p_corrected
        return bool(p < level)

    def to_dict(self) -> dict[str, Any]:
        """The result as plain JSON-safe types (NaN and infinities become None)."""
        return {
            "test": self.test,
            "comparison": self.comparison,
            "statistic": _json_safe(self.statistic),
            "df": _json_safe(self.df),
            "p": _json_safe(self.p),
            "p_corrected": _json_safe(self.p_corrected),
            "effect": self.effect,
            "effect_size": _json_safe(self.effect_size),
            "n": self.n,
            "verdict": self.verdict,
            "report": self.report,
            "extra": _json_safe(self.extra),
        }


def _json_safe(value: Any) -> Any:
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        number = float(value)
        return number if math.isfinite(number) else None
    if isinstance(value, Mapping):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, tuple | list | np.ndarray):
        return [_json_safe(v) for v in value]
    return str(value)


# ---------------------------------------------------------------------------------------------
# Formatting


def format_p(p: float) -> str:
    """A p-value as APA prints it: three decimals and no leading zero.

    Args:
        p: The p-value.

    Returns:
        ``".034"``, ``"< .001"`` below .001, ``"> .999"`` above .999, ``"n/a"`` for NaN.
    """
    if not math.isfinite(p):
        return "n/a"
    if p < 0.001:
        return "< .001"
    if p > 0.999:
        return "> .999"
    return _number(p, 3, leading_zero=False)


def _p_clause(p: float, name: str = "p") -> str:
    text = format_p(p)
    return f"{name} {text}" if text[0] in "<>" else f"{name} = {text}"


def _number(x: float, decimals: int, *, leading_zero: bool = True) -> str:
    if not math.isfinite(x):
        return "n/a" if math.isnan(x) else ("∞" if x > 0 else "-∞")
    text = f"{x:.{decimals}f}"
    if float(text) == 0.0:
        text = text.lstrip("-")
    if not leading_zero:
        text = text.replace("0.", ".", 1) if text.startswith(("0.", "-0.")) else text
    return text


def _df_text(df: Sequence[float]) -> str:
    return ", ".join(str(int(d)) if float(d).is_integer() else _number(d, 1) for d in df)


def _effect_clause(effect: str, value: float) -> str:
    symbol, bounded = _EFFECT_SYMBOLS.get(effect, (effect, False))
    return f"{symbol} = {_number(value, 2, leading_zero=not bounded)}"


def apa_report(
    symbol: str, statistic: float, df: Sequence[float] | None, p: float, effect: str, size: float
) -> str:
    """The APA string of a test, e.g. ``"t(9) = -4.21, p = .002, dz = -1.33"``.

    Args:
        symbol: Symbol of the statistic (``"t"``, ``"F"``, ``"W"``, ``"χ²"``, ``"z"``).
        statistic: Its value (two decimals; one for a rank sum ``W``).
        df: Degrees of freedom in parentheses (integers plain, others one decimal), or None.
        p: p-value, see :func:`format_p`.
        effect: Effect-size name (``"dz"``, ``"eta_p2"``, ``"r_rb"``, ``"kendall_w"``...).
        size: Effect-size value (two decimals; no leading zero for those bounded by 1).

    Returns:
        The report string.
    """
    head = symbol if df is None else f"{symbol}({_df_text(df)})"
    decimals = 1 if symbol == "W" else 2
    return (
        f"{head} = {_number(statistic, decimals)}, {_p_clause(p)}, {_effect_clause(effect, size)}"
    )


# ---------------------------------------------------------------------------------------------
# Input validation


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence the deprecation noise pingouin raises under recent pandas."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", FutureWarning)
        yield


def _check_alternative(alternative: str, name: str) -> None:
    if alternative not in ALTERNATIVES:
        raise StatsError(
            f"{name}: unknown alternative {alternative!r} (known: {', '.join(ALTERNATIVES)})"
        )


def _check_alpha(alpha: float, name: str) -> None:
    if not 0.0 < alpha < 1.0:
        raise StatsError(f"{name}: alpha must lie in (0, 1), got {alpha}")


def _vector(values: Any, name: str, what: str) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise StatsError(f"{name}: {what} must be one-dimensional, got shape {array.shape}")
    return array


def _paired(a: Any, b: Any, name: str) -> tuple[np.ndarray, np.ndarray, int]:
    """Both arrays with the incomplete pairs dropped, and how many were dropped."""
    x, y = _vector(a, name, "a"), _vector(b, name, "b")
    if x.shape != y.shape:
        raise StatsError(f"{name}: a and b must pair up, got {x.size} and {y.size} values")
    keep = np.isfinite(x) & np.isfinite(y)
    n = int(keep.sum())
    if n < MIN_PARTICIPANTS:
        raise InsufficientDataError(
            f"{name}: {n} complete pair(s) of {x.size}, need at least {MIN_PARTICIPANTS}"
        )
    return x[keep], y[keep], int(x.size - n)


def _single(values: Any, name: str) -> tuple[np.ndarray, int]:
    x = _vector(values, name, "values")
    keep = np.isfinite(x)
    n = int(keep.sum())
    if n < MIN_PARTICIPANTS:
        raise InsufficientDataError(
            f"{name}: {n} finite value(s) of {x.size}, need at least {MIN_PARTICIPANTS}"
        )
    return x[keep], int(x.size - n)


def _require_columns(frame: pd.DataFrame, columns: Sequence[str], name: str) -> None:
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise StatsError(
            f"{name}: missing column(s) {', '.join(map(repr, missing))} "
            f"(columns: {', '.join(map(str, frame.columns))})"
        )


def _wide(
    frame: pd.DataFrame, dv: str, within: str, subject: str, name: str
) -> tuple[pd.DataFrame, list[str]]:
    """Subjects x conditions, complete subjects only, and the ids of the dropped ones."""
    _require_columns(frame, [dv, within, subject], name)
    duplicated = frame.duplicated([subject, within], keep=False)
    if duplicated.any():
        first = frame[duplicated].iloc[0]
        who, level = first[subject], first[within]
        k = int(((frame[subject] == who) & (frame[within] == level)).sum())
        raise StatsError(
            f"{name}: {k} rows for {subject}={who!r}, {within}={level!r}; expected one per "
            "participant and condition (aggregate the trials first)"
        )
    levels = list(pd.unique(frame[within]))
    table = frame.pivot(index=subject, columns=within, values=dv).reindex(columns=levels)
    table = table.astype(float)
    complete = table.notna().all(axis=1)
    dropped = [str(s) for s in table.index[~complete]]
    table = table[complete]
    if len(levels) < 2:
        raise InsufficientDataError(f"{name}: {len(levels)} condition(s) in {within!r}, need 2+")
    if len(table) < MIN_PARTICIPANTS:
        raise InsufficientDataError(
            f"{name}: {len(table)} participant(s) with every condition of {within!r}, "
            f"need at least {MIN_PARTICIPANTS}"
        )
    return table, dropped


def _long(table: pd.DataFrame) -> pd.DataFrame:
    data = table.to_numpy(dtype=float)
    n, k = data.shape
    return pd.DataFrame(
        {
            _SUBJECT: np.repeat(np.arange(n), k),
            _WITHIN: np.tile(np.arange(k), n),
            _DV: data.ravel(),
        }
    )


def _dropped_extra(n_dropped: int, ids: Sequence[str] = ()) -> dict[str, float | str | bool]:
    extra: dict[str, float | str | bool] = {"n_dropped": float(n_dropped)}
    if n_dropped:
        who = f" ({', '.join(ids)})" if ids else ""
        extra["dropped"] = f"{n_dropped} participant(s) with missing values dropped{who}"
    return extra


def _check_not_constant(d: np.ndarray, name: str, what: str) -> None:
    if np.ptp(d) == 0.0:
        raise DegenerateDataError(f"{name}: every {what} equals {d[0]:g}; the test is undefined")


# ---------------------------------------------------------------------------------------------
# Verdicts


def _direction_verdict(
    la: str,
    lb: str,
    measure: str,
    direction: float,
    p: float,
    alpha: float,
    alternative: str,
) -> str:
    clause = _p_clause(p)
    if p < alpha:
        word = "lower" if direction < 0 else "higher"
        return f"{la} has a {word} {measure} than {lb} ({clause})"
    if alternative == "less":
        return f"no evidence that {la} has a lower {measure} than {lb} ({clause})"
    if alternative == "greater":
        return f"no evidence that {la} has a higher {measure} than {lb} ({clause})"
    return f"no significant difference in {measure} between {la} and {lb} ({clause})"


# ---------------------------------------------------------------------------------------------
# Paired comparisons


def _t_paired(
    x: np.ndarray, y: np.ndarray, alternative: str, alpha: float
) -> tuple[float, float, float, dict[str, float]]:
    with _quiet():
        row = pg.ttest(x, y, paired=True, alternative=alternative).iloc[0]
        hedges = float(pg.compute_effsize(x, y, paired=True, eftype="hedges"))
    d = x - y
    ci = sps.ttest_1samp(d, 0.0).confidence_interval(1.0 - alpha)
    numbers = {
        "dz": float(np.mean(d) / np.std(d, ddof=1)),
        "hedges_g": hedges,
        "ci_low": float(ci.low),
        "ci_high": float(ci.high),
        "ci_level": 1.0 - alpha,
    }
    return float(row["T"]), float(row["dof"]), float(row["p_val"]), numbers


def _wilcoxon(x: np.ndarray, alternative: str) -> tuple[float, float, float]:
    """Wilcoxon signed-rank of ``x`` (differences) against 0: W, p and the signed r_rb."""
    with _quiet():
        row = pg.wilcoxon(x, alternative=alternative, correction=False).iloc[0]
    rbc = float(row["RBC"])
    if alternative == "less":  # pingouin flips the sign for "less"; keep r > 0 <=> x > 0
        rbc = -rbc
    return float(row["W_val"]), float(row["p_val"]), rbc


def paired_comparison(
    a: Any,
    b: Any,
    *,
    comparison: str,
    labels: tuple[str, str] = ("a", "b"),
    alpha: float = 0.05,
    alternative: Alternative = "two-sided",
    measure: str = "value",
    normality_alpha: float = 0.05,
) -> TestResult:
    """Paired t-test or Wilcoxon signed-rank test of ``a - b``, chosen by normality.

    Both tests run; a Shapiro-Wilk test of the differences picks one (p below
    ``normality_alpha`` picks the Wilcoxon test) and ``extra`` holds the other's
    statistic and p-value.

    Args:
        a: One value per participant in the first condition.
        b: The same participants' values in the second condition, aligned with ``a``.
        comparison: What is compared, in words.
        labels: Names of the two conditions, used in the verdict.
        alpha: Significance level of the verdict.
        alternative: ``"less"`` tests whether ``a`` is below ``b``.
        measure: Name of the measure in the verdict, e.g. ``"effort"``.
        normality_alpha: Level of the Shapiro-Wilk test that picks the test.

    Returns:
        The chosen test: effect dz (Hedges g in ``extra``) for the t-test, the
        matched-pairs rank-biserial correlation for the Wilcoxon test.

    Raises:
        StatsError: On arrays that do not pair up or an unknown alternative.
        InsufficientDataError: With fewer than 3 complete pairs.
        DegenerateDataError: If every difference is the same.
    """
    name = "paired_comparison"
    _check_alternative(alternative, name)
    _check_alpha(alpha, name)
    x, y, n_dropped = _paired(a, b, name)
    d = x - y
    _check_not_constant(d, name, "difference a - b")
    normality_p = float(sps.shapiro(d).pvalue)
    t, dof, p_t, t_numbers = _t_paired(x, y, alternative, alpha)
    w, p_w, rbc = _wilcoxon(d, alternative)
    extra: dict[str, float | str | bool] = {
        "alternative": alternative,
        "alpha": alpha,
        "normality_test": "Shapiro-Wilk on the differences",
        "normality_p": normality_p,
        "mean_a": float(np.mean(x)),
        "mean_b": float(np.mean(y)),
        "mean_diff": float(np.mean(d)),
        "sd_diff": float(np.std(d, ddof=1)),
        "median_diff": float(np.median(d)),
        **t_numbers,
        **_dropped_extra(n_dropped),
    }
    use_wilcoxon = normality_p < normality_alpha
    la, lb = labels
    if use_wilcoxon:
        extra.update({"chosen": "Wilcoxon (differences not normal)", "t": t, "t_p": p_t})
        extra["t_df"] = dof
        extra["r_rb"] = rbc
        direction = rbc if alternative == "two-sided" else (-1.0 if alternative == "less" else 1.0)
        return TestResult(
            test="Wilcoxon signed-rank",
            comparison=comparison,
            statistic=w,
            df=None,
            p=p_w,
            p_corrected=None,
            effect="r_rb",
            effect_size=rbc,
            n=x.size,
            verdict=_direction_verdict(la, lb, measure, direction, p_w, alpha, alternative),
            report=apa_report("W", w, None, p_w, "r_rb", rbc),
            extra=extra,
        )
    extra.update({"chosen": "t-test (differences normal)", "wilcoxon_W": w, "wilcoxon_p": p_w})
    extra["r_rb"] = rbc
    dz = t_numbers["dz"]
    return TestResult(
        test="paired t-test",
        comparison=comparison,
        statistic=t,
        df=(dof,),
        p=p_t,
        p_corrected=None,
        effect="dz",
        effect_size=dz,
        n=x.size,
        verdict=_direction_verdict(la, lb, measure, dz, p_t, alpha, alternative),
        report=apa_report("t", t, (dof,), p_t, "dz", dz),
        extra=extra,
    )


def non_inferiority(
    a: Any,
    b: Any,
    *,
    margin: float,
    comparison: str,
    labels: tuple[str, str] = ("a", "b"),
    alpha: float = 0.05,
    measure: str = "value",
    lower_is_better: bool = True,
    n_boot: int = 2000,
    seed: int = 0,
) -> TestResult:
    """One-sided test that ``a`` is no worse than ``b`` by more than ``margin``.

    With ``lower_is_better`` (effort, time) the null hypothesis is
    ``mean(a - b) >= margin`` and the alternative ``mean(a - b) < margin``: a
    paired t-test of the differences shifted by the margin (the relevant half of
    a TOST). ``extra`` holds the ``1 - 2 alpha`` confidence interval of the mean
    difference (non-inferiority holds iff its bound lies inside the margin), a
    percentile bootstrap interval of the same level, and a Wilcoxon test of the
    shifted differences as a check that does not assume normality.

    Args:
        a: One value per participant with the new condition.
        b: The same participants' values with the reference condition.
        margin: Largest difference still counted as "no worse" [units of the values],
            positive.
        comparison: What is compared, in words.
        labels: Names of the two conditions, used in the verdict.
        alpha: One-sided significance level.
        measure: Name of the measure in the verdict.
        lower_is_better: Whether lower values are better.
        n_boot: Bootstrap resamples.
        seed: Seed of the bootstrap's generator.

    Returns:
        The t-test result; effect dz of the unshifted differences, the shifted one
        (``(mean - margin) / sd``) in ``extra["dz_shifted"]``.

    Raises:
        StatsError: On a margin that is not positive, or arrays that do not pair up.
        InsufficientDataError: With fewer than 3 complete pairs.
        DegenerateDataError: If every difference is the same.
    """
    name = "non_inferiority"
    _check_alpha(alpha, name)
    if not (math.isfinite(margin) and margin > 0):
        raise StatsError(f"{name}: margin must be a positive number, got {margin}")
    x, y, n_dropped = _paired(a, b, name)
    d = x - y
    _check_not_constant(d, name, "difference a - b")
    alternative: Alternative = "less" if lower_is_better else "greater"
    shift = margin if lower_is_better else -margin
    with _quiet():
        row = pg.ttest(d, shift, alternative=alternative).iloc[0]
    t, dof, p = float(row["T"]), float(row["dof"]), float(row["p_val"])
    mean, sd = float(np.mean(d)), float(np.std(d, ddof=1))
    level = 1.0 - 2.0 * alpha
    ci = sps.ttest_1samp(d, 0.0).confidence_interval(level)
    boot = sps.bootstrap(
        (d,),
        np.mean,
        confidence_level=level,
        n_resamples=n_boot,
        method="percentile",
        rng=np.random.default_rng(seed),
    ).confidence_interval
    _, p_w, _ = _wilcoxon(d - shift, alternative)
    extra: dict[str, float | str | bool] = {
        "alternative": alternative,
        "alpha": alpha,
        "margin": float(margin),
        "lower_is_better": lower_is_better,
        "mean_a": float(np.mean(x)),
        "mean_b": float(np.mean(y)),
        "mean_diff": mean,
        "sd_diff": sd,
        "dz_shifted": (mean - shift) / sd,
        "ci_level": level,
        "ci_low": float(ci.low),
        "ci_high": float(ci.high),
        "boot_ci_low": float(boot.low),
        "boot_ci_high": float(boot.high),
        "normality_p": float(sps.shapiro(d).pvalue),
        "wilcoxon_shifted_p": p_w,
        **_dropped_extra(n_dropped),
    }
    la, lb = labels
    bound, word = (float(ci.high), "upper") if lower_is_better else (float(ci.low), "lower")
    numbers = (
        f"mean difference {_number(mean, 3)}, {level:.0%} CI {word} bound "
        f"{_number(bound, 3)}, margin {margin:g}, {_p_clause(p)}"
    )
    if p < alpha:
        verdict = (
            f"{la} is no worse than {lb} in {measure} within the margin {margin:g} ({numbers})"
        )
    else:
        verdict = f"{la} is not shown to be no worse than {lb} in {measure} ({numbers})"
    return _tost_result(
        "TOST non-inferiority",
        comparison,
        (t, dof, p),
        (mean, sd, level, float(ci.low), float(ci.high)),
        x.size,
        f"margin = {margin:g}",
        verdict,
        extra,
    )


def equivalence(
    a: Any,
    b: Any,
    *,
    bound: float,
    comparison: str,
    labels: tuple[str, str] = ("a", "b"),
    alpha: float = 0.05,
    measure: str = "value",
) -> TestResult:
    """Two one-sided tests (TOST) that ``mean(a - b)`` lies within ``(-bound, bound)``.

    Args:
        a: One value per participant in the first condition.
        b: The same participants' values in the second condition.
        bound: Half-width of the equivalence region [units of the values], positive.
        comparison: What is compared, in words.
        labels: Names of the two conditions, used in the verdict.
        alpha: Level of each one-sided test.
        measure: Name of the measure in the verdict.

    Returns:
        The TOST result: the p-value is the larger of the two one-sided p-values and
        the statistic the t of that test; both tests are in ``extra``.

    Raises:
        StatsError: On a bound that is not positive, or arrays that do not pair up.
        InsufficientDataError: With fewer than 3 complete pairs.
        DegenerateDataError: If every difference is the same.
    """
    name = "equivalence"
    _check_alpha(alpha, name)
    if not (math.isfinite(bound) and bound > 0):
        raise StatsError(f"{name}: bound must be a positive number, got {bound}")
    x, y, n_dropped = _paired(a, b, name)
    d = x - y
    _check_not_constant(d, name, "difference a - b")
    with _quiet():
        p = float(pg.tost(x, y, bound=float(bound), paired=True).iloc[0]["pval"])
        low = pg.ttest(d, -bound, alternative="greater").iloc[0]
        high = pg.ttest(d, bound, alternative="less").iloc[0]
    t_low, p_low, t_high, p_high = (
        float(low["T"]),
        float(low["p_val"]),
        float(high["T"]),
        float(high["p_val"]),
    )
    dof = float(low["dof"])
    t = t_low if p_low >= p_high else t_high
    mean, sd = float(np.mean(d)), float(np.std(d, ddof=1))
    level = 1.0 - 2.0 * alpha
    ci = sps.ttest_1samp(d, 0.0).confidence_interval(level)
    extra: dict[str, float | str | bool] = {
        "alpha": alpha,
        "bound": float(bound),
        "t_lower": t_low,
        "p_lower": p_low,
        "t_upper": t_high,
        "p_upper": p_high,
        "mean_diff": mean,
        "sd_diff": sd,
        "ci_level": level,
        "ci_low": float(ci.low),
        "ci_high": float(ci.high),
        **_dropped_extra(n_dropped),
    }
    la, lb = labels
    numbers = (
        f"mean difference {_number(mean, 3)}, {level:.0%} CI [{_number(float(ci.low), 3)}, "
        f"{_number(float(ci.high), 3)}], bounds ±{bound:g}, {_p_clause(p)}"
    )
    if p < alpha:
        verdict = f"{la} and {lb} are equivalent in {measure} ({numbers})"
    else:
        verdict = f"equivalence of {la} and {lb} in {measure} is not shown ({numbers})"
    return _tost_result(
        "TOST equivalence",
        comparison,
        (t, dof, p),
        (mean, sd, level, float(ci.low), float(ci.high)),
        x.size,
        f"bounds = ±{bound:g}",
        verdict,
        extra,
    )


def _tost_result(
    test: str,
    comparison: str,
    t_dof_p: tuple[float, float, float],
    difference: tuple[float, float, float, float, float],
    n: int,
    tail: str,
    verdict: str,
    extra: Mapping[str, float | str | bool],
) -> TestResult:
    """The record of a TOST-type test on paired differences.

    ``difference`` is (mean, sd, CI level, CI low, CI high); ``tail`` ends the
    report (the margin or the bounds).
    """
    t, dof, p = t_dof_p
    mean, sd, level, low, high = difference
    report = (
        f"t({_df_text((dof,))}) = {_number(t, 2)}, {_p_clause(p)}, ΔM = {_number(mean, 2)}, "
        f"{level:.0%} CI [{_number(low, 2)}, {_number(high, 2)}], {tail}"
    )
    return TestResult(
        test=test,
        comparison=comparison,
        statistic=t,
        df=(dof,),
        p=p,
        p_corrected=None,
        effect="dz",
        effect_size=mean / sd,
        n=n,
        verdict=verdict,
        report=report,
        extra=extra,
    )


# ---------------------------------------------------------------------------------------------
# More than two conditions


def _level_means(table: pd.DataFrame) -> dict[str, float | str | bool]:
    return {f"mean[{level}]": float(table[level].mean()) for level in table.columns}


def _omnibus_verdict(what: str, levels: str, p: float, alpha: float) -> str:
    if p < alpha:
        return f"{what} differs across {levels} ({_p_clause(p)})"
    return f"no significant difference in {what} across {levels} ({_p_clause(p)})"


def _levels_text(table: pd.DataFrame, within: str) -> str:
    return f"{within} ({', '.join(str(c) for c in table.columns)})"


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

    Args:
        frame: Long format, one row per participant and condition.
        dv: Column of the dependent variable.
        within: Column of the condition.
        subject: Column of the participant.
        comparison: What is compared, in words.
        alpha: Significance level of the verdict and of Mauchly's test.
        correction: ``"auto"`` applies the Greenhouse-Geisser correction when
            Mauchly's test rejects sphericity, ``"always"`` and ``"never"`` as named;
            ``extra["correction"]`` says what was done.
        measure: Name of the measure in the verdict; ``dv`` by default.

    Returns:
        F with its (possibly corrected) degrees of freedom and p, partial η².

    Raises:
        StatsError: On a missing column, several rows per cell or an unknown correction.
        InsufficientDataError: With fewer than 2 conditions or 3 complete participants.
        DegenerateDataError: If the values do not vary within participants.
    """
    name = "rm_anova"
    _check_alpha(alpha, name)
    if correction not in ("auto", "always", "never"):
        raise StatsError(f"{name}: unknown correction {correction!r} (known: auto, always, never)")
    table, dropped = _wide(frame, dv, within, subject, name)
    residual = table.to_numpy() - table.to_numpy().mean(axis=1, keepdims=True)
    _check_not_constant(residual.ravel(), name, "within-participant deviation")
    data = _long(table)
    with _quiet():
        aov = pg.rm_anova(
            data, dv=_DV, within=_WITHIN, subject=_SUBJECT, correction=True, effsize="np2"
        ).iloc[0]
        if table.shape[1] > 2:
            spher = pg.sphericity(data, dv=_DV, within=_WITHIN, subject=_SUBJECT, alpha=alpha)
            mauchly_w, mauchly_p = float(spher.W), float(spher.pval)
            eps = float(pg.epsilon(data, dv=_DV, within=_WITHIN, subject=_SUBJECT))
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
    extra: dict[str, float | str | bool] = {
        "alpha": alpha,
        "correction": how,
        "gg_applied": apply,
        "epsilon_gg": eps,
        "mauchly_W": mauchly_w,
        "mauchly_p": mauchly_p,
        "sphericity": not violated,
        "F_df1_uncorrected": df1,
        "F_df2_uncorrected": df2,
        "p_uncorrected": p_unc,
        "p_gg": p_gg,
        **_level_means(table),
        **_dropped_extra(len(dropped), dropped),
    }
    what = measure or dv
    verdict = _omnibus_verdict(what, _levels_text(table, within), p, alpha)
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
        verdict=verdict,
        report=apa_report("F", f_value, df, p, "eta_p2", np2),
        extra=extra,
    )


def friedman(
    frame: pd.DataFrame,
    dv: str,
    within: str,
    subject: str,
    *,
    comparison: str,
    alpha: float = 0.05,
    measure: str | None = None,
) -> TestResult:
    """Friedman test across the conditions, with Kendall's W (both corrected for ties).

    Args:
        frame: Long format, one row per participant and condition.
        dv: Column of the dependent variable.
        within: Column of the condition.
        subject: Column of the participant.
        comparison: What is compared, in words.
        alpha: Significance level of the verdict.
        measure: Name of the measure in the verdict; ``dv`` by default.

    Returns:
        χ² with ``k - 1`` degrees of freedom, its p and Kendall's W.

    Raises:
        StatsError: On a missing column or several rows per cell.
        InsufficientDataError: With fewer than 2 conditions or 3 complete participants.
        DegenerateDataError: If every participant has the same value in every condition.
    """
    name = "friedman"
    _check_alpha(alpha, name)
    table, dropped = _wide(frame, dv, within, subject, name)
    residual = table.to_numpy() - table.to_numpy().mean(axis=1, keepdims=True)
    _check_not_constant(residual.ravel(), name, "within-participant deviation")
    with _quiet():
        row = pg.friedman(_long(table), dv=_DV, within=_WITHIN, subject=_SUBJECT).iloc[0]
    q, dof, p, w = float(row["Q"]), float(row["ddof1"]), float(row["p_unc"]), float(row["W"])
    extra: dict[str, float | str | bool] = {
        "alpha": alpha,
        **{f"median[{c}]": float(table[c].median()) for c in table.columns},
        **_dropped_extra(len(dropped), dropped),
    }
    what = measure or dv
    verdict = _omnibus_verdict(what, _levels_text(table, within), p, alpha)
    return TestResult(
        test="Friedman",
        comparison=comparison,
        statistic=q,
        df=(dof,),
        p=p,
        p_corrected=None,
        effect="kendall_w",
        effect_size=w,
        n=len(table),
        verdict=verdict,
        report=apa_report("χ²", q, (dof,), p, "kendall_w", w),
        extra=extra,
    )


def repeated_measures(
    frame: pd.DataFrame,
    dv: str,
    within: str,
    subject: str,
    *,
    comparison: str,
    alpha: float = 0.05,
    measure: str | None = None,
    normality_alpha: float = 0.05,
) -> TestResult:
    """Repeated-measures ANOVA or Friedman test, chosen by the normality of the residuals.

    The residuals of the additive model (value minus participant mean minus
    condition mean plus grand mean) go through a Shapiro-Wilk test; p below
    ``normality_alpha`` picks :func:`friedman`, otherwise :func:`rm_anova`. The
    other test's statistic and p-value are in ``extra``.

    Args:
        frame: Long format, one row per participant and condition.
        dv: Column of the dependent variable.
        within: Column of the condition.
        subject: Column of the participant.
        comparison: What is compared, in words.
        alpha: Significance level of the verdict.
        measure: Name of the measure in the verdict; ``dv`` by default.
        normality_alpha: Level of the Shapiro-Wilk test that picks the test.

    Returns:
        The chosen test's result.

    Raises:
        StatsError: As :func:`rm_anova`.
        InsufficientDataError: As :func:`rm_anova`.
        DegenerateDataError: As :func:`rm_anova`.
    """
    table, _ = _wide(frame, dv, within, subject, "repeated_measures")
    values = table.to_numpy()
    residual = (
        values - values.mean(axis=1, keepdims=True) - values.mean(axis=0) + values.mean()
    ).ravel()
    _check_not_constant(residual, "repeated_measures", "residual")
    normality_p = float(sps.shapiro(residual).pvalue)
    kwargs: dict[str, Any] = {"comparison": comparison, "alpha": alpha, "measure": measure}
    anova = rm_anova(frame, dv, within, subject, **kwargs)
    rank = friedman(frame, dv, within, subject, **kwargs)
    chosen, other = (rank, anova) if normality_p < normality_alpha else (anova, rank)
    extra = {
        **chosen.extra,
        "normality_test": "Shapiro-Wilk on the residuals",
        "normality_p": normality_p,
        "chosen": f"{chosen.test} (residuals {'not ' if chosen is rank else ''}normal)",
        "other_test": other.test,
        "other_statistic": other.statistic,
        "other_p": other.p,
        "other_report": other.report,
    }
    return replace(chosen, extra=extra)


def posthoc_wilcoxon(
    frame: pd.DataFrame,
    dv: str,
    within: str,
    subject: str,
    *,
    alpha: float = 0.05,
    alternative: Alternative = "two-sided",
    measure: str | None = None,
) -> list[TestResult]:
    """Pairwise Wilcoxon signed-rank tests between the conditions, Holm-corrected.

    Args:
        frame: Long format, one row per participant and condition.
        dv: Column of the dependent variable.
        within: Column of the condition.
        subject: Column of the participant.
        alpha: Significance level of the verdicts.
        alternative: Alternative of each test of ``first - second`` (conditions in
            order of appearance).
        measure: Name of the measure in the verdicts; ``dv`` by default.

    Returns:
        One result per pair of conditions, ``p_corrected`` filled.

    Raises:
        StatsError: As :func:`friedman`.
        InsufficientDataError: As :func:`friedman`.
        DegenerateDataError: If the differences of a pair are all the same.
    """
    name = "posthoc_wilcoxon"
    _check_alternative(alternative, name)
    table, dropped = _wide(frame, dv, within, subject, name)
    what = measure or dv
    results = []
    for first, second in itertools.combinations(table.columns, 2):
        d = (table[first] - table[second]).to_numpy()
        _check_not_constant(d, name, f"difference {first} - {second}")
        w, p, rbc = _wilcoxon(d, alternative)
        direction = rbc if alternative == "two-sided" else (-1.0 if alternative == "less" else 1.0)
        results.append(
            TestResult(
                test="Wilcoxon signed-rank",
                comparison=f"{what}: {first} vs {second}",
                statistic=w,
                df=None,
                p=p,
                p_corrected=None,
                effect="r_rb",
                effect_size=rbc,
                n=len(table),
                verdict=_direction_verdict(
                    str(first), str(second), what, direction, p, alpha, alternative
                ),
                report=apa_report("W", w, None, p, "r_rb", rbc),
                extra={
                    "alternative": alternative,
                    "alpha": alpha,
                    "median_diff": float(np.median(d)),
                    **_dropped_extra(len(dropped), dropped),
                },
            )
        )
    return holm(results)


# ---------------------------------------------------------------------------------------------
# Multiple comparisons


def holm(results: Sequence[TestResult]) -> list[TestResult]:
    """Holm-Bonferroni correction of a family of tests.

    Fills ``p_corrected``, appends the corrected p to each report and, when the
    correction removes a test's significance (at the test's own ``alpha``),
    says so in its verdict. Tests with a NaN p-value are left out of the family
    and keep ``p_corrected`` NaN.

    Args:
        results: The family, in any order.

    Returns:
        The same tests, in the same order, corrected.
    """
    ps = np.array([r.p for r in results], dtype=float)
    finite = np.isfinite(ps)
    corrected = np.full(ps.shape, np.nan)
    if finite.any():
        corrected[finite] = multipletests(ps[finite], method="holm")[1]
    out = []
    for result, p_holm in zip(results, corrected, strict=True):
        alpha = float(result.extra.get("alpha", 0.05))
        verdict, report = result.verdict, result.report
        if math.isfinite(p_holm):
            clause = _p_clause(p_holm, "p_Holm")
            report = f"{report}, {clause}"
            if result.p < alpha <= p_holm:
                verdict = f"{verdict}; not significant after Holm correction ({clause})"
        out.append(replace(result, p_corrected=p_holm, verdict=verdict, report=report))
    return out


# ---------------------------------------------------------------------------------------------
# Trends, one-sample tests, reliability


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
) -> TestResult:
    """Linear mixed model ``dv ~ time`` with a random intercept per participant.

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

    Returns:
        The slope [dv units per time unit] as effect, its z, p and CI in ``extra``.

    Raises:
        StatsError: On a missing column or an unknown alternative.
        InsufficientDataError: With fewer than 3 participants or 2 distinct times.
        DegenerateDataError: If the dependent variable does not vary.
    """
    name = "mixed_model_trend"
    _check_alternative(alternative, name)
    _check_alpha(alpha, name)
    _require_columns(frame, [dv, time, subject], name)
    data = pd.DataFrame(
        {
            "y": pd.to_numeric(frame[dv], errors="coerce").astype(float),
            "t": pd.to_numeric(frame[time], errors="coerce").astype(float),
            "g": frame[subject].astype(str),
        }
    )
    complete = np.isfinite(data["y"]) & np.isfinite(data["t"])
    n_rows_dropped = int((~complete).sum())
    data = data[complete].reset_index(drop=True)
    n = int(data["g"].nunique())
    if n < MIN_PARTICIPANTS:
        raise InsufficientDataError(
            f"{name}: {n} participant(s) with data, need at least {MIN_PARTICIPANTS}"
        )
    if data["t"].nunique() < 2:
        raise InsufficientDataError(f"{name}: {time!r} takes a single value; no trend to fit")
    _check_not_constant(data["y"].to_numpy(), name, f"value of {dv!r}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fit = smf.mixedlm("y ~ t", data, groups=data["g"]).fit(reml=True)
    slope, se, z = float(fit.params["t"]), float(fit.bse["t"]), float(fit.tvalues["t"])
    if alternative == "two-sided":
        p = float(fit.pvalues["t"])
    else:
        p = float(sps.norm.cdf(z) if alternative == "less" else sps.norm.sf(z))
    ci = fit.conf_int(alpha=alpha).loc["t"]
    notes = sorted({str(w.message).splitlines()[0] for w in caught})
    extra: dict[str, float | str | bool] = {
        "alternative": alternative,
        "alpha": alpha,
        "se": se,
        "z": z,
        "ci_level": 1.0 - alpha,
        "ci_low": float(ci.iloc[0]),
        "ci_high": float(ci.iloc[1]),
        "intercept": float(fit.params["Intercept"]),
        "group_var": float(np.asarray(fit.cov_re)[0, 0]),
        "residual_var": float(fit.scale),
        "n_obs": float(len(data)),
        "converged": bool(fit.converged),
        "n_rows_dropped": float(n_rows_dropped),
    }
    if notes:
        extra["fit_warnings"] = "; ".join(notes)
    what = measure or dv
    clause = f"slope {_number(slope, 3)} per unit of {time}, {_p_clause(p)}"
    if p < alpha:
        verdict = f"{what} {'falls' if slope < 0 else 'rises'} over {time} ({clause})"
    elif alternative == "less":
        verdict = f"no evidence that {what} falls over {time} ({clause})"
    elif alternative == "greater":
        verdict = f"no evidence that {what} rises over {time} ({clause})"
    else:
        verdict = f"no significant trend of {what} over {time} ({clause})"
    report = (
        f"b = {_number(slope, 3)}, {1 - alpha:.0%} CI [{_number(float(ci.iloc[0]), 3)}, "
        f"{_number(float(ci.iloc[1]), 3)}], z = {_number(z, 2)}, {_p_clause(p)}"
    )
    return TestResult(
        test="linear mixed model",
        comparison=comparison,
        statistic=z,
        df=None,
        p=p,
        p_corrected=None,
        effect="slope",
        effect_size=slope,
        n=n,
        verdict=verdict,
        report=report,
        extra=extra,
    )


def one_sample_wilcoxon(
    values: Any,
    *,
    mu: float,
    comparison: str,
    alpha: float = 0.05,
    alternative: Alternative = "two-sided",
    label: str = "the values",
) -> TestResult:
    """Wilcoxon signed-rank test of ``values - mu`` (e.g. Likert scores vs neutral 4).

    Args:
        values: One value per participant; NaN values are dropped.
        mu: Reference value.
        comparison: What is compared, in words.
        alpha: Significance level of the verdict.
        alternative: ``"greater"`` tests whether the values lie above ``mu``.
        label: Name of the values in the verdict, e.g. ``"recognize ratings"``.

    Returns:
        W, p and the matched-pairs rank-biserial correlation (positive above ``mu``);
        ``extra["dz"]`` is ``mean(values - mu) / sd``.

    Raises:
        StatsError: On an unknown alternative.
        InsufficientDataError: With fewer than 3 finite values.
        DegenerateDataError: If every value equals ``mu``.
    """
    name = "one_sample_wilcoxon"
    _check_alternative(alternative, name)
    _check_alpha(alpha, name)
    x, n_dropped = _single(values, name)
    d = x - mu
    if not np.any(d != 0.0):
        raise DegenerateDataError(f"{name}: every value equals mu = {mu:g}; the test is undefined")
    w, p, rbc = _wilcoxon(d, alternative)
    sd = float(np.std(d, ddof=1))
    extra: dict[str, float | str | bool] = {
        "alternative": alternative,
        "alpha": alpha,
        "mu": float(mu),
        "median": float(np.median(x)),
        "mean": float(np.mean(x)),
        "dz": float(np.mean(d)) / sd if sd > 0 else math.nan,
        **_dropped_extra(n_dropped),
    }
    clause = f"median {_number(float(np.median(x)), 2)}, {_p_clause(p)}"
    if p < alpha:
        side = (
            "below"
            if (rbc < 0 if alternative == "two-sided" else alternative == "less")
            else "above"
        )
        verdict = f"{label} lie {side} {mu:g} ({clause})"
    else:
        verdict = f"{label} do not differ significantly from {mu:g} ({clause})"
    return TestResult(
        test="one-sample Wilcoxon",
        comparison=comparison,
        statistic=w,
        df=None,
        p=p,
        p_corrected=None,
        effect="r_rb",
        effect_size=rbc,
        n=x.size,
        verdict=verdict,
        report=apa_report("W", w, None, p, "r_rb", rbc),
        extra=extra,
    )


def cronbach_alpha(
    frame_wide: pd.DataFrame, *, ci: float = 0.95
) -> tuple[float, tuple[float, float]]:
    """Cronbach's α of a scale and its confidence interval.

    Args:
        frame_wide: One row per participant, one column per item; participants with
            a missing answer are dropped.
        ci: Level of the confidence interval.

    Returns:
        α and its ``ci`` interval (pingouin's F-based interval, rounded to 3 decimals);
        NaN when the total score does not vary.

    Raises:
        InsufficientDataError: With fewer than 2 items or 3 complete participants.
    """
    name = "cronbach_alpha"
    table = frame_wide.apply(pd.to_numeric, errors="coerce").dropna(axis=0, how="any")
    if table.shape[1] < 2:
        raise InsufficientDataError(f"{name}: {table.shape[1]} item(s), need at least 2")
    if len(table) < MIN_PARTICIPANTS:
        raise InsufficientDataError(
            f"{name}: {len(table)} complete participant(s), need at least {MIN_PARTICIPANTS}"
        )
    if float(table.sum(axis=1).var(ddof=1)) == 0.0:
        return math.nan, (math.nan, math.nan)
    with _quiet(), np.errstate(divide="ignore", invalid="ignore"):
        value, interval = pg.cronbach_alpha(data=table, ci=ci, nan_policy="listwise")
    return float(value), (float(interval[0]), float(interval[1]))
