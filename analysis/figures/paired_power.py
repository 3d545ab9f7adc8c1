"""How a sweep's settings move power against a reference setting, study by study.

Reads :func:`analysis.power.paired.paired_table`: one panel per hypothesis, one
row per other grid point, its difference of P(supported) from the reference
point's (on the study seeds both ran) with Tango's 95 % score interval, a line at
zero, and the count of studies the setting won and lost beside it.
"""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd
from matplotlib.figure import Figure

from analysis.figures.style import FigureError, subplots

_BLUE = "#0072B2"


def paired_power_figure(
    paired: pd.DataFrame, labels: Mapping[int, str] | None = None, title: str = ""
) -> Figure:
    """Differences of P(supported) from the reference point, with intervals, per hypothesis.

    Args:
        paired: A paired table; with several n, the largest is drawn.
        labels: Each point's name (default ``point K``).
        title: The figure's title.

    Raises:
        FigureError: For an empty table or one that lacks the paired columns.
    """
    from analysis.power.paired import PAIRED_COLUMNS

    missing = [c for c in PAIRED_COLUMNS if c not in paired.columns]
    if missing:
        raise FigureError(f"the paired table lacks {', '.join(missing)}")
    if paired.empty:
        raise FigureError("the paired table is empty")
    rows = paired[paired["n"] == paired["n"].max()]
    names = list(dict.fromkeys(rows["hypothesis"]))
    points = sorted(set(rows["point"].astype(int)))
    reference = int(rows["reference"].iloc[0])

    def name_of(point: int) -> str:
        return (labels or {}).get(point, f"point {point}")

    fig, axes = subplots(
        1, len(names), figsize=(2.7 * len(names) + 1.2, 0.9 + 0.45 * len(points)), squeeze=False
    )
    for col, (ax, name) in enumerate(zip(axes[0], names, strict=True)):
        h = rows[rows["hypothesis"] == name]
        for _, r in h.iterrows():
            y = points.index(int(r["point"]))
            ax.plot([r["ci_low"], r["ci_high"]], [y, y], color=_BLUE, lw=1.6)
            ax.plot([r["difference"]], [y], "o", color=_BLUE, ms=4)
            ax.text(1.04, y, f"+{int(r['only_point'])} -{int(r['only_reference'])}",
                    va="center", fontsize=7)  # fmt: skip
        ax.axvline(0.0, color="black", lw=0.8, ls="--")
        ax.set_xlim(-1.0, 1.0)
        ax.set_ylim(len(points) - 0.5, -0.5)
        ax.set_yticks(range(len(points)), [name_of(p) for p in points] if col == 0 else [])
        ax.set_xlabel(f"P(supported) minus {name_of(reference)}'s", fontsize=8)
        ax.set_title(f"{name} (n = {int(rows['n'].iloc[0])}, {int(h['studies'].max())} pairs)",
                     fontsize=9)  # fmt: skip
    if title:
        fig.suptitle(title, fontsize=10)
    return fig
