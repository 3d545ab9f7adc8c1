"""The questionnaire figure: diverging stacked bars, one per Likert scale."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from analysis.figures.style import LIKERT_COLOURS, FigureError, subplots
from analysis.figures.tables import ordered, require
from analysis.load import Run


def likert_counts(
    survey: pd.DataFrame, low: int = 1, high: int = 7, scales: Sequence[str] = ()
) -> pd.DataFrame:
    """Share of answers of each value per scale.

    Args:
        survey: The survey table (``scale``, ``value``).
        low: Lowest value of the scale.
        high: Highest value of the scale.
        scales: Preferred order of the scales (the others follow by appearance).

    Returns:
        One row per scale, one column per value ``low..high``, shares in [0, 1].

    Raises:
        FigureError: If the survey is empty or an answer is outside ``low..high``.
    """
    require(survey, ["scale", "value"], "survey")
    values = pd.to_numeric(survey["value"], errors="coerce")
    outside = values.notna() & ((values < low) | (values > high) | (values % 1 != 0))
    if outside.any():
        raise FigureError(
            f"survey answers must be whole numbers in {low}..{high}; got "
            f"{sorted(set(values[outside].tolist()))}"
        )
    frame = pd.DataFrame({"scale": survey["scale"].astype(str), "value": values}).dropna()
    counts = pd.crosstab(frame["scale"], frame["value"].astype(int))
    counts = counts.reindex(columns=range(low, high + 1), fill_value=0)
    counts = counts.reindex(ordered(frame["scale"], scales))
    return counts.div(counts.sum(axis=1), axis=0)


def likert_figure(data: Run | pd.DataFrame, low: int = 1, high: int = 7) -> Figure:
    """Diverging stacked bars of the questionnaire, one bar per scale.

    The neutral middle answer is split half left, half right of zero.

    Args:
        data: The run, or its survey table. With a run, the scale's range and
            order come from the protocol.
        low: Lowest value of the scale (ignored with a run that records it).
        high: Highest value of the scale (ignored with a run that records it).

    Returns:
        The figure; the title says when the answers are synthetic.

    Raises:
        FigureError: If there is no survey answer.
    """
    order: list[str] = []
    if isinstance(data, Run):
        survey = data.survey
        spec = data.protocol.get("survey") or {}
        low, high = int(spec.get("low", low)), int(spec.get("high", high))
        order = [str(s) for s in spec.get("scales", {})]
    else:
        survey = data
    if survey.empty:
        raise FigureError("the run has no survey answers")
    shares = likert_counts(survey, low, high, order) * 100
    levels = [int(v) for v in shares.columns]
    n_levels = len(levels)
    mid = (n_levels - 1) / 2
    palette = (
        LIKERT_COLOURS
        if n_levels == 7
        else matplotlib.colormaps["PuOr"](np.linspace(0, 1, n_levels))
    )
    y = np.arange(len(shares))[::-1]
    fig, ax = subplots(1, 1, figsize=(7.2, 0.9 + 0.5 * len(shares)))
    neutral = shares.iloc[:, n_levels // 2].to_numpy() / 2 if n_levels % 2 else 0.0
    left = -shares.iloc[:, : n_levels // 2].sum(axis=1).to_numpy() - neutral
    for i in range(n_levels):
        width = shares.iloc[:, i].to_numpy()
        ax.barh(y, width, left=left, color=palette[i], edgecolor="white", lw=0.5, height=0.65)
        left = left + width
    ax.axvline(0, color="black", lw=0.8)
    lim = 100
    ax.set_xlim(-lim, lim)
    ticks = np.arange(-100, 101, 25)
    ax.set_xticks(ticks, [f"{abs(t)}" for t in ticks])
    ax.set_yticks(y, [str(s) for s in shares.index])
    ax.set_xlabel("share of answers [%]  (disagree left, agree right)")
    n = survey.groupby("scale")["value"].count()
    for yi, scale in zip(y, shares.index, strict=True):
        ax.text(lim, yi, f" n = {int(n.get(scale, 0))}", va="center", ha="left", fontsize=7)
    names = {low: "strongly disagree", high: "strongly agree"}
    if n_levels % 2:
        names[int(low + mid)] = "neutral"
    patches = [
        Patch(color=palette[i], label=f"{v} {names.get(v, '')}".strip())
        for i, v in enumerate(levels)
    ]
    fig.legend(
        handles=patches, loc="outside lower center", ncols=n_levels, frameon=False, fontsize=7
    )
    synthetic = "synthetic" in survey.columns and bool(
        survey["synthetic"].astype("boolean").fillna(False).any()
    )
    suffix = " (synthetic answers, not people's)" if synthetic else ""
    ax.set_title(f"Questionnaire, {n_levels}-point Likert scales{suffix}", fontsize=10)
    return fig
