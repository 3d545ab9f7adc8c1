"""Figures of the simulation experiments and of the user study (DESIGN §7, §10).

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot
(importing this package never switches the matplotlib backend); :func:`save`
writes one as PNG. Colours are the Okabe-Ito colour-blind safe palette; axes
carry units.

- :mod:`~analysis.figures.style`: colours, names, phase titles, new figures.
- :mod:`~analysis.figures.output`: :func:`save`, :func:`figure_png`.
- :mod:`~analysis.figures.experiments`: the E1-E3 figures (:func:`experiment_figure`).
- :mod:`~analysis.figures.tables`: what the study figures read from a run.
- :mod:`~analysis.figures.marks`: significance brackets from typed test results.
- :mod:`~analysis.figures.effort`: effort per condition in each phase.
- :mod:`~analysis.figures.learning`: effort over the repetitions of a phase.
- :mod:`~analysis.figures.beta`: the robot's share of control over a trial.
- :mod:`~analysis.figures.trajectory`: end-effector paths from above.
- :mod:`~analysis.figures.likert`: diverging bars of the questionnaire.
- :mod:`~analysis.figures.variants`: effort per round of every assistant (the ablation).
- :mod:`~analysis.figures.study`: every study figure of a run.
- :mod:`~analysis.figures.power_curve`: P(supported) against n of simulated studies.
- :mod:`~analysis.figures.paired_power`: a sweep's settings against a reference, study by study.
- :mod:`~analysis.figures.verdict_map`: P(supported) over a sweep's varied assumptions.
"""

from __future__ import annotations

from analysis.figures.beta import beta_figure
from analysis.figures.effort import effort_figure
from analysis.figures.experiments import (
    FIGURES,
    experiment_figure,
    new_tasks_figure,
    recognition_figure,
    return_figure,
)
from analysis.figures.learning import learning_curve_figure
from analysis.figures.likert import likert_counts, likert_figure
from analysis.figures.marks import SignificanceMark, SignificanceTest, significance_marks
from analysis.figures.output import figure_png, save
from analysis.figures.paired_power import paired_power_figure
from analysis.figures.power_curve import power_curve_figure
from analysis.figures.study import study_figures
from analysis.figures.style import (
    COLOURS,
    LABELS,
    LIKERT_COLOURS,
    PAPER_NAMES,
    PHASE_TITLES,
    FigureError,
    colour,
    label,
    phase_title,
)
from analysis.figures.tables import mean_ci, participant_means
from analysis.figures.trajectory import trajectory_figure
from analysis.figures.variants import round_means, variants_figure
from analysis.figures.verdict_map import verdict_map_figure

__all__ = [
    "COLOURS",
    "FIGURES",
    "LABELS",
    "LIKERT_COLOURS",
    "PAPER_NAMES",
    "PHASE_TITLES",
    "FigureError",
    "SignificanceMark",
    "SignificanceTest",
    "beta_figure",
    "colour",
    "effort_figure",
    "experiment_figure",
    "figure_png",
    "label",
    "learning_curve_figure",
    "likert_counts",
    "likert_figure",
    "mean_ci",
    "new_tasks_figure",
    "paired_power_figure",
    "participant_means",
    "phase_title",
    "power_curve_figure",
    "recognition_figure",
    "return_figure",
    "round_means",
    "save",
    "significance_marks",
    "study_figures",
    "trajectory_figure",
    "variants_figure",
    "verdict_map_figure",
]
