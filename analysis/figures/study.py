"""Every study figure a run has the data for (:func:`study_figures`)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from matplotlib.figure import Figure

from analysis.figures.beta import beta_figure
from analysis.figures.effort import effort_figure
from analysis.figures.learning import learning_curve_figure
from analysis.figures.likert import likert_figure
from analysis.figures.marks import SignificanceMark, SignificanceTest
from analysis.figures.style import FigureError
from analysis.figures.trajectory import trajectory_figure
from analysis.load import Run


def study_figures(
    run: Run, tests: Iterable[SignificanceMark | SignificanceTest] = ()
) -> dict[str, Figure]:
    """Every study figure the run has the data for, by name.

    Args:
        run: The run.
        tests: Comparisons to mark on the effort figure.

    Returns:
        ``effort``, ``learning-curve`` (with a ``learn`` phase), ``beta``,
        ``trajectories`` and ``likert`` (with survey answers), as far as the run
        allows; a figure whose data are missing is left out.
    """
    makers: dict[str, Any] = {
        "effort": lambda: effort_figure(run, list(tests)),
        "learning-curve": lambda: learning_curve_figure(run),
        "beta": lambda: beta_figure(run),
        "trajectories": lambda: trajectory_figure(run),
        "likert": lambda: likert_figure(run),
    }
    out: dict[str, Figure] = {}
    for name, make in makers.items():
        try:
            out[name] = make()
        except FigureError:
            continue
    return out
