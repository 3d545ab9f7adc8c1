"""The power curve of simulated studies: P(verdict = supported) against participants.

Reads a :func:`analysis.power.verdict_table` (``sari power --simulate``): one
panel per hypothesis, the estimate at each n of the grid with its binomial
confidence interval, the target power as a dashed line and the smallest n
that reaches it (:func:`analysis.power.smallest_n`) in the panel's title.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from analysis.figures.style import FigureError, subplots

_BLUE = "#0072B2"
_GREY = "#999999"


def power_curve_figure(
    table: pd.DataFrame, target: float = 0.8, point: int | None = None, title: str = ""
) -> Figure:
    """P(supported) with its interval against n, one panel per hypothesis.

    Args:
        table: A verdict table (:func:`analysis.power.verdict_table`).
        target: The target power drawn as a dashed line.
        point: The grid point to draw (default: the table's first).
        title: The figure's title (e.g. the protocol and the number of studies).

    Returns:
        The figure.

    Raises:
        FigureError: If the table lacks columns or has no rows for the point.
    """
    # lazy: analysis.power loads pingouin, which loads pyplot
    from analysis.power.simulated import (
        TABLE_COLUMNS,
        smallest_n,
    )

    missing = [c for c in TABLE_COLUMNS if c not in table.columns]
    if missing:
        raise FigureError(f"the verdict table lacks {', '.join(missing)}")
    if table.empty:
        raise FigureError("the verdict table is empty")
    point = int(table["point"].iloc[0]) if point is None else point
    rows = table[table["point"] == point]
    if rows.empty:
        raise FigureError(f"no rows of point {point} in the verdict table")
    names = list(dict.fromkeys(rows["hypothesis"]))
    needs = smallest_n(rows, target).set_index("hypothesis")
    fig, axes = subplots(
        1, len(names), figsize=(max(4.8, 2.8 * len(names) + 0.6), 3.0), squeeze=False
    )
    ns = sorted(rows["n"].unique())
    for ax, name in zip(axes[0], names, strict=True):
        h = rows[rows["hypothesis"] == name].sort_values("n")
        p = h["p_supported"].to_numpy(dtype=float)
        err = np.vstack([p - h["ci_low"].to_numpy(), h["ci_high"].to_numpy() - p])
        ax.axhline(target, color=_GREY, linestyle="--", linewidth=1)
        ax.errorbar(h["n"], p, yerr=err, color=_BLUE, marker="o", capsize=3, linewidth=1.5)
        n_needed = needs.loc[name, "n_target"]
        reached = (
            f"{target:.0%} power from n = {n_needed}"
            if n_needed is not None
            else f"{target:.0%} power: none up to n = {max(ns)}"
        )
        ax.set_title(f"{name}: {reached}", fontsize=9)
        if (h["not_evidence"] == h["studies"]).all():
            ax.text(
                0.5,
                0.5,
                "not evidence\n(synthetic answers)",
                transform=ax.transAxes,
                ha="center",
                va="center",
                color=_GREY,
                fontsize=8,
            )
        ax.set_xticks(ns)
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel("participants n")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("P(verdict = supported)")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig
