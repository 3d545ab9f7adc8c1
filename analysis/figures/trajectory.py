"""The path figure: end-effector paths seen from above, per task."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from analysis.figures.style import COLOURS, FigureError, colour, label, subplots
from analysis.figures.tables import ordered, require, with_trial_info
from analysis.load import Run


def trajectory_figure(
    data: Run | tuple[pd.DataFrame, pd.DataFrame],
    max_points: int = 200,
) -> Figure:
    """Top-down end-effector paths, one panel per task, coloured by condition.

    Args:
        data: The run, or ``(steps, trials)`` (steps need ``participant``,
            ``trial_id``, ``t`` [s], ``ee_x`` and ``ee_y`` [m]; trials need
            ``task``, ``condition`` and ``target_x/y`` [m]).
        max_points: Points kept per path (evenly spaced) to keep the figure light.

    Returns:
        The figure; a cross marks each task's target, a dot each path's start.

    Raises:
        FigureError: If the tables lack columns or hold no steps.
    """
    if isinstance(data, Run):
        steps = data.step_table(["t", "ee_x", "ee_y"])
        trials = data.trials
    else:
        steps, trials = data
    require(steps, ["participant", "trial_id", "t", "ee_x", "ee_y"], "steps")
    require(trials, ["participant", "trial_id", "task", "condition"], "trials")
    frame = with_trial_info(steps, trials, ["task", "condition"])
    if frame.empty:
        raise FigureError("no steps belong to a trial of the trials table")
    frame = frame.sort_values(["participant", "trial_id", "t"], kind="mergesort")
    tasks = ordered(frame["task"], list(data.tasks) if isinstance(data, Run) else [])
    conditions = ordered(frame["condition"], list(COLOURS))
    cols = min(len(tasks), 4)
    rows_n = math.ceil(len(tasks) / cols)
    fig, axes = subplots(
        rows_n, cols, figsize=(0.6 + 3.0 * cols, 0.8 + 2.9 * rows_n), squeeze=False,
    )  # fmt: skip
    for ax, task in zip(axes.flat, tasks, strict=False):
        sub = frame[frame["task"] == task]
        for (_, _, cond), path in sub.groupby(["participant", "trial_id", "condition"], sort=False):
            xy = path[["ee_x", "ee_y"]].to_numpy(dtype=float)
            if len(xy) > max_points:
                xy = xy[np.linspace(0, len(xy) - 1, max_points).round().astype(int)]
            ax.plot(xy[:, 0], xy[:, 1], color=colour(str(cond)), lw=0.9, alpha=0.7)
            ax.plot(xy[0, 0], xy[0, 1], "o", color=colour(str(cond)), ms=2.5)
        if {"target_x", "target_y"} <= set(trials.columns):
            goal = trials.loc[trials["task"] == task, ["target_x", "target_y"]].astype(float)
            goal = goal.dropna().round(3).drop_duplicates()
            ax.scatter(
                goal["target_x"], goal["target_y"], marker="x", s=40, color="black", zorder=4
            )
        ax.set_title(f"task: {task}")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(color="0.92", lw=0.6)
    for ax in list(axes.flat)[len(tasks) :]:
        ax.set_visible(False)
    handles: list[Line2D] = [
        Line2D([], [], color=colour(c), lw=2, label=label(c)) for c in conditions
    ]
    handles.append(Line2D([], [], color="black", marker="x", ls="none", label="target"))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), frameon=False)
    fig.suptitle("End-effector paths seen from above", fontsize=10)
    return fig
