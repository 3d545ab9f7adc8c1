"""The conditions' names: the protocol's, used everywhere, with the paper's beside them once."""

from __future__ import annotations

from analysis.figures import PAPER_NAMES
from analysis.load import Run


def conditions_text(run: Run) -> str:
    """The run's conditions by their protocol names, each with the paper's name if it has one.

    The report's text, tables and figures all use the protocol names (``sari``,
    ``bayes``, ``noassist``...); this line, in the run's table, is the only
    place that says what the paper calls them.
    """
    parts = []
    for condition in run.conditions:
        paper = PAPER_NAMES.get(condition)
        parts.append(f"{condition} (the paper's {paper})" if paper else condition)
    return ", ".join(parts)
