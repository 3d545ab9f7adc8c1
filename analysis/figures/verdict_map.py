"""The verdict map of a sweep: P(verdict = supported) over one or two varied assumptions.

Reads a :func:`analysis.power.verdict_table` of ``sari sweep``, whose label
columns name the varied keys: one heat map per hypothesis, the first key's
values across, the second's (if any) down, each cell coloured by the estimate
(0 to 1, the colour-blind safe *cividis* map) and annotated with it and its
binomial confidence interval. A sweep over more than two keys is a table only.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from analysis.figures.style import FigureError, subplots

MAX_KEYS = 2
"""Most varied keys a verdict map draws."""


def _values(rows: pd.DataFrame, key: str | None) -> list[str]:
    return [""] if key is None else list(dict.fromkeys(rows[key].astype(str)))


def _short(key: str) -> str:
    """A varied key as an axis label: a participant setting without its section."""
    return key.removeprefix("participants.simulated.")


def _cell_text(row: pd.Series) -> str:
    """The estimate, its interval and how many studies were not evaluable or not evidence."""
    text = f"{row['p_supported']:.2f}\n[{row['ci_low']:.2f}, {row['ci_high']:.2f}]"
    if row["not_evidence"]:
        text += f"\n{int(row['not_evidence'])} not evidence"
    if row["not_evaluable"]:
        text += f"\n{int(row['not_evaluable'])} not evaluable"
    return text


def verdict_map_figure(table: pd.DataFrame, keys: Sequence[str], title: str = "") -> Figure:
    """One heat map of P(supported) per hypothesis over the varied keys.

    Args:
        table: A verdict table with a column per varied key; with several n,
            the largest is drawn.
        keys: The varied keys (one or two columns of ``table``).
        title: The figure's title.

    Returns:
        The figure.

    Raises:
        FigureError: For no key or more than :data:`MAX_KEYS`, a key that is not a
            column, or an empty table.
    """
    if not 1 <= len(keys) <= MAX_KEYS:
        raise FigureError(f"a verdict map draws 1 or {MAX_KEYS} varied keys, got {len(keys)}")
    from analysis.power.simulated import (
        TABLE_COLUMNS,  # lazy: analysis.power loads pingouin, which loads pyplot
    )

    missing = [c for c in (*TABLE_COLUMNS, *keys) if c not in table.columns]
    if missing:
        raise FigureError(f"the verdict table lacks {', '.join(missing)}")
    if table.empty:
        raise FigureError("the verdict table is empty")
    rows = table[table["n"] == table["n"].max()]
    x_key, y_key = keys[0], (keys[1] if len(keys) > 1 else None)
    xs, ys = _values(rows, x_key), _values(rows, y_key)
    names = list(dict.fromkeys(rows["hypothesis"]))
    width = max(2.6, 1.0 + 1.05 * len(xs))
    fig, axes = subplots(
        1,
        len(names),
        figsize=(max(5.6, width * len(names) + 0.8), 1.2 + 0.8 * len(ys)),
        squeeze=False,
    )
    image = None
    for ax, name in zip(axes[0], names, strict=True):
        h = rows[rows["hypothesis"] == name]
        grid = np.full((len(ys), len(xs)), np.nan)
        for _, r in h.iterrows():
            i = ys.index(str(r[y_key])) if y_key else 0
            j = xs.index(str(r[x_key]))
            grid[i, j] = r["p_supported"]
            ink = "black" if r["p_supported"] > 0.6 else "white"
            ax.text(j, i, _cell_text(r), ha="center", va="center", fontsize=7, color=ink)
        image = ax.imshow(grid, cmap="cividis", vmin=0.0, vmax=1.0, aspect="auto")
        ax.set_xticks(range(len(xs)), xs, fontsize=8)
        ax.set_yticks(range(len(ys)), ys if y_key else [], fontsize=8)
        ax.set_xlabel(_short(x_key), fontsize=8)
        if y_key:
            ax.set_ylabel(_short(y_key), fontsize=8)
        ax.set_title(f"{name} (n = {int(rows['n'].iloc[0])})", fontsize=9)
    if image is not None:
        fig.colorbar(image, ax=list(axes[0]), label="P(verdict = supported)", shrink=0.9)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig
