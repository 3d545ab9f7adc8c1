"""Effort over the learning phase's retraining rounds, one line per assistant (the ablation)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from analysis.figures.style import COLOURS, FigureError, label, phase_title, subplots
from analysis.figures.tables import mean_ci, phase_conditions, require, trials_of
from analysis.load import Run
from analysis.schema import BASELINE

_PALETTE = ("#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9", "#F0E442")
"""Okabe-Ito colours for conditions the shared palette does not name, in turn."""


def round_means(
    trials: pd.DataFrame, phase: str, condition: str, round_size: int, value: str = "effort"
) -> pd.DataFrame:
    """Per participant and round, the mean of ``value`` of one condition in one phase.

    Args:
        trials: The trials table (``participant, phase, condition, repetition, value``).
        phase: The phase.
        condition: The condition.
        round_size: Repetitions per task in one round (round r holds repetitions
            ``(r - 1) * round_size .. r * round_size - 1``).
        value: The column to average.

    Returns:
        Columns ``participant``, ``round`` (from 1) and ``value``.
    """
    rows = trials[(trials["phase"] == phase) & (trials["condition"].astype(str) == condition)]
    out = pd.DataFrame(
        {
            "participant": rows["participant"].astype(str),
            "round": rows["repetition"].astype(int) // round_size + 1,
            value: pd.to_numeric(rows[value], errors="coerce").astype(float),
        }
    )
    return out.groupby(["participant", "round"], sort=True)[value].mean().reset_index()


def variants_figure(
    data: Run | pd.DataFrame,
    phase: str = "learn",
    round_size: int = 3,
    n_rounds: int = 3,
    labels: Mapping[str, str] | None = None,
    value: str = "effort",
) -> Figure:
    """Effort per retraining round of every assisted condition of ``phase``, No Assist as a line.

    Each assisted condition is a line of its participants' round means with the
    95 % Student-t confidence interval as error bars (conditions slightly
    offset along x); No Assist is a horizontal line with its confidence band.

    Args:
        data: The run, or its trials table.
        phase: The phase whose rounds make the x axis.
        round_size: Repetitions per task in one round.
        n_rounds: Rounds drawn.
        labels: Name of each condition in words (default: the shared names).
        value: The trials column to draw.

    Returns:
        One panel.

    Raises:
        FigureError: If the phase has no trials or the table lacks columns.
    """
    trials = trials_of(data)
    require(trials, ["participant", "phase", "condition", "repetition", value], "trials")
    if not (trials["phase"] == phase).any():
        raise FigureError(f"no trials in phase {phase!r}")
    names = dict(labels or {})
    conds = [c for c in phase_conditions(data, trials, phase) if c != BASELINE]
    fig, ax = subplots(1, 1, figsize=(7.0, 4.2))
    xs = np.arange(1, n_rounds + 1)
    width = 0.3 / max(len(conds), 1)
    taken = {COLOURS[c] for c in conds if c in COLOURS}
    spare = iter([c for c in _PALETTE if c not in taken] * 3)
    markers = "osD^vP*X"
    for i, cond in enumerate(conds):
        means = round_means(trials, phase, cond, round_size, value)
        stats = [mean_ci(means.loc[means["round"] == r, value].to_numpy()) for r in xs]
        ys = np.array([m for m, _ in stats])
        halves = np.array([h for _, h in stats])
        shift = (i - (len(conds) - 1) / 2) * width
        col = COLOURS.get(cond) or next(spare)
        ax.errorbar(
            xs + shift,
            ys,
            yerr=np.nan_to_num(halves),
            fmt=f"{markers[i % len(markers)]}-",
            color=col,
            capsize=3,
            lw=1.6,
            label=names.get(cond, label(cond)),
        )
    na = trials[(trials["phase"] == phase) & (trials["condition"].astype(str) == BASELINE)]
    if not na.empty:
        per = na.assign(v=pd.to_numeric(na[value], errors="coerce").astype(float))
        mean, spread = mean_ci(per.groupby(per["participant"].astype(str))["v"].mean().to_numpy())
        ax.axhline(mean, color=COLOURS[BASELINE], ls="--", lw=1.4, label=label(BASELINE))
        if np.isfinite(spread):
            ax.axhspan(mean - spread, mean + spread, color=COLOURS[BASELINE], alpha=0.15, lw=0)
    ax.set_xticks(xs, [f"round {r}" for r in xs])
    ax.set_xlim(0.6, n_rounds + 0.4)
    ax.set_ylabel(f"{value} (mean over participants, 95 % CI)")
    ax.set_title(f"{phase_title(phase)}: {value} per retraining round and assistant")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return fig
