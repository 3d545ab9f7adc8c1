"""The sentences of a hypothesis' summary: decisions, verdicts, means, coefficients."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from analysis.stats import TestResult, format_p


def decision(supported: bool) -> str:
    """``"supported"`` or ``"not supported"``."""
    return "supported" if supported else "not supported"


def verdicts(tests: Sequence[TestResult]) -> str:
    """Every test's verdict with its estimate, its CI and its Holm-corrected p."""
    return "; ".join(f"{t.verdict} [{estimate_text(t)}, Holm p {holm_text(t)}]" for t in tests)


def estimate_text(test: TestResult) -> str:
    """``"estimate -0.12, 95 % CI [-0.20, -0.04]"``: what the claim is about, with its interval."""
    details = test.details
    value = getattr(details, "mean", None)
    if value is None and test.ci is not None:
        value = 0.5 * (test.ci.low + test.ci.high)
    head = "estimate n/a" if value is None else f"estimate {float(value):.3f}"
    if test.ci is None:
        return head
    ci = test.ci
    return f"{head}, {ci.level:.0%} CI [{ci.low:.3f}, {ci.high:.3f}]"


def holm_text(test: TestResult) -> str:
    """``"= .034"`` or ``"< .001"``: the corrected p (the raw one before the correction)."""
    text = format_p(test.p_corrected if test.p_corrected is not None else test.p)
    return text if text[0] in "<>" else f"= {text}"


def mean_text(label: str, values: pd.Series | np.ndarray) -> str:
    """``"label 0.42"``: the mean of ``values``, NaN ignored (``n/a`` if none)."""
    array = np.asarray(values, dtype=float)
    return f"{label} {np.nanmean(array):.2f}" if np.isfinite(array).any() else f"{label} n/a"


def coefficient(x: float) -> str:
    """A coefficient bounded by 1 as APA prints it (two decimals, no leading zero)."""
    if not math.isfinite(x):
        return "n/a"
    return f"{x:.2f}".replace("0.", ".", 1)


def dropped_note(n_nan: int, dv: str) -> str:
    """The sentence on trials dropped for a missing ``dv`` (empty if none)."""
    return f" {n_nan} trial(s) without a recorded {dv} were dropped." if n_nan else ""


def checks_text(checks: Sequence[dict[str, object]]) -> str:
    """The criteria besides the tests that failed, one sentence each (empty if all met)."""
    out = []
    for c in checks:
        if c["met"]:
            continue
        value = c["value"]
        shown = f"{value:.3f}" if isinstance(value, float) and math.isfinite(value) else "n/a"
        out.append(f" Not met: {c['criterion']} (value {shown}).")
    return "".join(out)
