"""Significance brackets: which tests mark which pair of conditions, and how.

A test result names the conditions it compares and their phases as typed
fields (:class:`analysis.stats.TestResult`'s ``conditions``, ``phase`` and
``reference_phase``); nothing is read from its wording.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Protocol

from matplotlib.axes import Axes


class SignificanceTest(Protocol):
    """What a bracket reads of a test result (:class:`analysis.stats.TestResult`)."""

    @property
    def p(self) -> float:
        """Raw p value."""

    @property
    def p_corrected(self) -> float | None:
        """Holm-corrected p value (None before the correction)."""

    @property
    def conditions(self) -> tuple[str, str] | None:
        """The two conditions compared, if the test compares two."""

    @property
    def phase(self) -> str | None:
        """Phase of the first condition (None: any phase)."""

    @property
    def same_phase(self) -> bool:
        """Whether both conditions come from one phase."""


SignificanceMark = tuple[str, str, str, float]
"""``(phase, condition_a, condition_b, p_corrected)``: one bracket of the effort figure."""


def significance_marks(
    tests: Iterable[SignificanceMark | SignificanceTest],
    conditions: Iterable[str] = (),
) -> list[SignificanceMark]:
    """Turn test results into ``(phase, condition_a, condition_b, p_corrected)`` marks.

    A test marks its ``conditions`` in its ``phase``; a test that compares no two
    conditions, or two conditions of different phases, is left out; one that
    names no phase is drawn in every phase holding both conditions (phase
    ``""``). The Holm-corrected p value is used where known.

    Args:
        tests: Tuples or ``TestResult`` records.
        conditions: Known condition names; tests of other names are left out.

    Returns:
        The marks.
    """
    known = set(conditions)
    marks: list[SignificanceMark] = []
    for test in tests:
        if isinstance(test, tuple):
            phase, a, b, p = test
            marks.append((str(phase), str(a), str(b), float(p)))
            continue
        pair = test.conditions
        if pair is None or not test.same_phase or (known and not set(pair) <= known):
            continue
        corrected = test.p_corrected
        p = float(test.p if corrected is None else corrected)
        marks.append((test.phase or "", str(pair[0]), str(pair[1]), p))
    return marks


def stars(p: float) -> str:
    """``"** (p = .004)"``: the stars of a p value and the value."""
    if not math.isfinite(p):
        return "n/a"
    stars = "***" if p < 0.001 else "**" if p < 0.01 else "*" if p < 0.05 else "n.s."
    shown = "p < .001" if p < 0.001 else f"p = {p:.3f}".replace("0.", ".", 1)
    return f"{stars} ({shown})"


def bracket(ax: Axes, x0: float, x1: float, y: float, height: float, text: str) -> None:
    """Draw a bracket from ``x0`` to ``x1`` at height ``y`` with ``text`` above it."""
    ax.plot([x0, x0, x1, x1], [y, y + height, y + height, y], color="black", lw=0.9)
    ax.text((x0 + x1) / 2, y + height, text, ha="center", va="bottom", fontsize=8)
