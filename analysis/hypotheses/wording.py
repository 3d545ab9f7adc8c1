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
    """Every test's verdict with its Holm-corrected p."""
    return "; ".join(f"{t.verdict} [Holm p {holm_text(t)}]" for t in tests)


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
