"""The learning curve: effort over the repetitions of a phase, retraining marked."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from analysis.errors import AnalysisError
from analysis.figures.style import FigureError, colour, label, phase_title, subplots
from analysis.figures.tables import mean_ci, ordered, phase_conditions, require, trials_of
from analysis.load import Run


def _retrain_every(data: Run | pd.DataFrame, phase: str) -> int:
    if isinstance(data, Run):
        try:
            return int(data.phase(phase).get("retrain_every") or 0)
        except AnalysisError:
            return 0
    return 0


def learning_curve_figure(
    data: Run | pd.DataFrame,
    phase: str = "learn",
    retrain_every: int | None = None,
    value: str = "effort",
) -> Figure:
    """Effort over the repetitions of a phase per task: mean and 95 % CI over participants.

    Every trial is drawn too (a small faint dot), and the shared y axis runs
    from 0 to above the largest plotted value (trial, mean or CI end), so no
    trial and no interval is cut off.

    Args:
        data: The run, or its trials table.
        phase: The phase whose repetitions make the x axis.
        retrain_every: Trials between two retraining rounds, marked by dashed
            lines (default: the protocol's ``retrain_every`` of ``phase``; 0 for none).
        value: The trials column to draw.

    Returns:
        One panel per task of the phase.

    Raises:
        FigureError: If the phase has no trials or the table lacks columns.
    """
    trials = trials_of(data)
    require(trials, ["participant", "phase", "task", "condition", value], "trials")
    rows = trials[trials["phase"] == phase].copy()
    if rows.empty:
        raise FigureError(f"no trials in phase {phase!r}")
    if "repetition" not in rows.columns:
        rows["repetition"] = rows.groupby(["participant", "task", "condition"]).cumcount()
    rows["n"] = rows["repetition"].astype(int) + 1
    rows[value] = pd.to_numeric(rows[value], errors="coerce").astype(float)
    every = _retrain_every(data, phase) if retrain_every is None else retrain_every
    tasks = ordered(rows["task"])
    conds = phase_conditions(data, trials, phase)
    n_max = int(rows["n"].max())
    plotted: list[float] = [0.0]
    fig, axes = subplots(
        1,
        len(tasks),
        figsize=(1.0 + 3.6 * len(tasks), 3.4),
        sharey=True,
        squeeze=False,
    )
    for ax, task in zip(axes[0], tasks, strict=True):
        for offset, cond in zip(np.linspace(-0.08, 0.08, len(conds)), conds, strict=True):
            sub = rows[(rows["task"] == task) & (rows["condition"] == cond)]
            if sub.empty:
                continue
            per = sub.groupby(["n", "participant"])[value].mean().unstack("participant")
            ci = [mean_ci(row) for row in per.to_numpy(dtype=float)]
            x = per.index.to_numpy(dtype=float) + offset
            mu_a = np.array([c[0] for c in ci])
            half_a = np.array([c[1] for c in ci])
            for col in per.columns:
                ax.plot(x, per[col].to_numpy(float), ".", color=colour(cond), alpha=0.3, ms=3)
            ax.plot(x, mu_a, "o-", color=colour(cond), label=label(cond), lw=1.6, ms=4)
            ok = np.isfinite(half_a)
            plotted += [*per.to_numpy(float).ravel(), *(mu_a[ok] + half_a[ok]), *mu_a]
            ax.errorbar(
                x[ok], mu_a[ok], yerr=half_a[ok], fmt="none", ecolor=colour(cond), capsize=3
            )
        if every > 0:
            for k, after in enumerate(range(every, n_max, every), start=1):
                ax.axvline(after + 0.5, color="black", ls="--", lw=0.9)
                ax.text(
                    after + 0.5, 1.0, f" retrain {k}", transform=ax.get_xaxis_transform(),
                    fontsize=7, va="top", ha="left",
                )  # fmt: skip
        ax.set_xticks(range(1, n_max + 1))
        ax.set_xlim(0.5, n_max + 0.5)
        ax.set_xlabel("trial of the task [-]")
        ax.set_title(f"task: {task}")
        ax.grid(axis="y", color="0.9", lw=0.6)
    # limits from the data, set once all panels are drawn (a limit set while drawing
    # freezes the shared axis at the panels drawn so far)
    top = float(np.nanmax(plotted))
    axes[0][0].set_ylim(0.0, top * 1.08 if top > 0 else 1.0)
    axes[0][0].set_ylabel("human effort [-]" if value == "effort" else value)
    axes[0][0].legend(frameon=False, fontsize=8, loc="best")
    fig.suptitle(
        f"{phase_title(phase)}: effort over repetitions (mean and 95 % CI over participants)",
        fontsize=10,
    )
    return fig
