"""The sentences a paper would write about a test: numbers in APA style, verdicts in words.

Nothing here computes a statistic; every function words numbers it is given.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

# How each effect size is printed in a report, and whether it is bounded by 1 (no leading zero).
EFFECT_SYMBOLS: dict[str, tuple[str, bool]] = {
    "dz": ("dz", False),
    "eta_p2": ("ηp²", True),
    "r_rb": ("r", True),
    "slope": ("b", False),
}
"""Effect name -> (symbol, bounded by 1)."""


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
    return number(p, 3, leading_zero=False)


def p_clause(p: float, name: str = "p") -> str:
    """``"p = .034"`` or ``"p < .001"`` (``name`` in place of ``p``)."""
    text = format_p(p)
    return f"{name} {text}" if text[0] in "<>" else f"{name} = {text}"


def number(x: float, decimals: int, *, leading_zero: bool = True) -> str:
    """``x`` with ``decimals`` decimals, no negative zero, ``n/a`` and ``∞`` spelled out."""
    if not math.isfinite(x):
        return "n/a" if math.isnan(x) else ("∞" if x > 0 else "-∞")
    text = f"{x:.{decimals}f}"
    if float(text) == 0.0:
        text = text.lstrip("-")
    if not leading_zero:
        text = text.replace("0.", ".", 1) if text.startswith(("0.", "-0.")) else text
    return text


def df_text(df: Sequence[float]) -> str:
    """Degrees of freedom: integers plain, others with one decimal."""
    return ", ".join(str(int(d)) if float(d).is_integer() else number(d, 1) for d in df)


def effect_clause(effect: str, value: float) -> str:
    """``"dz = -1.33"``, ``"r = .71"``: the effect's symbol and value."""
    symbol, bounded = EFFECT_SYMBOLS.get(effect, (effect, False))
    return f"{symbol} = {number(value, 2, leading_zero=not bounded)}"


def apa_report(
    symbol: str, statistic: float, df: Sequence[float] | None, p: float, effect: str, size: float
) -> str:
    """The APA string of a test, e.g. ``"t(9) = -4.21, p = .002, dz = -1.33"``.

    Args:
        symbol: Symbol of the statistic (``"t"``, ``"F"``, ``"W"``, ``"χ²"``, ``"z"``).
        statistic: Its value (two decimals; one for a rank sum ``W``).
        df: Degrees of freedom in parentheses (integers plain, others one decimal), or None.
        p: p-value, see :func:`format_p`.
        effect: Effect-size name (``"dz"``, ``"eta_p2"``, ``"r_rb"``, ``"slope"``).
        size: Effect-size value (two decimals; no leading zero for those bounded by 1).

    Returns:
        The report string.
    """
    head = symbol if df is None else f"{symbol}({df_text(df)})"
    decimals = 1 if symbol == "W" else 2
    return f"{head} = {number(statistic, decimals)}, {p_clause(p)}, {effect_clause(effect, size)}"


def omnibus_verdict(what: str, levels: str, p: float, alpha: float) -> str:
    """The verdict of an omnibus test of ``what`` across ``levels``."""
    if p < alpha:
        return f"{what} differs across {levels} ({p_clause(p)})"
    return f"no significant difference in {what} across {levels} ({p_clause(p)})"


def levels_text(within: str, levels: Iterable[object]) -> str:
    """``"round (1, 2, 3)"``: a factor and its levels."""
    return f"{within} ({', '.join(str(c) for c in levels)})"


def trend_verdict(
    what: str, time: str, slope: float, p: float, alpha: float, alternative: str
) -> str:
    """The verdict of a mixed-model trend of ``what`` over ``time``."""
    clause = f"slope {number(slope, 3)} per unit of {time}, {p_clause(p)}"
    if p < alpha:
        return f"{what} {'falls' if slope < 0 else 'rises'} over {time} ({clause})"
    if alternative == "less":
        return f"no evidence that {what} falls over {time} ({clause})"
    if alternative == "greater":
        return f"no evidence that {what} rises over {time} ({clause})"
    return f"no significant trend of {what} over {time} ({clause})"


def trend_report(slope: float, level: float, low: float, high: float, z: float, p: float) -> str:
    """The report of a mixed-model slope: ``"b = -0.021, 95% CI [...], z = ..., p = ..."``."""
    return (
        f"b = {number(slope, 3)}, {level:.0%} CI [{number(low, 3)}, "
        f"{number(high, 3)}], z = {number(z, 2)}, {p_clause(p)}"
    )


def holm_wording(
    verdict: str, report: str, p: float, p_holm: float, alpha: float
) -> tuple[str, str]:
    """Verdict and report after the Holm correction: the corrected p, and a lost significance."""
    clause = p_clause(p_holm, "p_Holm")
    if p < alpha <= p_holm:
        verdict = f"{verdict}; not significant after Holm correction ({clause})"
    return verdict, f"{report}, {clause}"
