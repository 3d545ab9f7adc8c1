"""The look shared by every figure: colours, names, phase titles, the figure itself.

Colours are the Okabe-Ito colour-blind safe palette. A figure is a
:class:`matplotlib.figure.Figure` made here, never through pyplot, so drawing
one leaves the process's matplotlib backend alone.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from matplotlib.figure import Figure

from analysis.errors import AnalysisError

COLOURS: Mapping[str, str] = {
    "sari": "#0072B2",
    "dagger": "#E69F00",
    "dropout": "#D55E00",
    "noassist": "#999999",
    "bayes": "#009E73",
    "sari_task": "#56B4E9",
    "sari_all": "#CC79A7",
}
"""Colour of each condition (Okabe-Ito)."""

PAPER_NAMES: Mapping[str, str] = {
    "sari": "Ours",
    "dagger": "DAgger",
    "dropout": "DropoutDAgger",
    "noassist": "No Assist",
    "bayes": "Bayes",
}
"""What the paper calls each condition (the report says it once, beside the protocol's names)."""

LABELS: Mapping[str, str] = {name: name for name in (*COLOURS, *PAPER_NAMES)}
"""Name of each condition in figures: its protocol name, as the report's text and tables
write it, so that one condition has one name everywhere (see :data:`PAPER_NAMES`)."""

PHASE_TITLES: Mapping[str, str] = {
    "known_demos": "Demonstrations (known tasks)",
    "known": "Known tasks",
    "learn": "New tasks",
    "revisit": "Revisited tasks",
}
"""Title of each phase of the paper's protocol."""

LIKERT_COLOURS: tuple[str, ...] = (
    "#D55E00",
    "#E69F00",
    "#F3C98B",
    "#D0D0D0",
    "#A8D5F2",
    "#56B4E9",
    "#0072B2",
)
"""Colours of a 7-point scale, disagree (Okabe-Ito vermillion) to agree (blue)."""

_OTHER = "#000000"


class FigureError(AnalysisError, ValueError):
    """A figure cannot be drawn from the given tables (no data, missing columns...)."""


def colour(condition: str) -> str:
    """Colour of a condition (black for one the palette does not know)."""
    return COLOURS.get(condition, _OTHER)


def label(condition: str) -> str:
    """Name of a condition in figures: its protocol name (see :data:`LABELS`)."""
    return LABELS.get(condition, condition)


def phase_title(phase: str) -> str:
    """Title of a phase in words."""
    return PHASE_TITLES.get(phase, phase.replace("_", " ").capitalize())


def subplots(
    nrows: int, ncols: int, *, figsize: tuple[float, float], **kwargs: Any
) -> tuple[Figure, Any]:
    """A new figure with constrained layout and its grid of axes (``Figure.subplots``)."""
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(nrows, ncols, **kwargs)
