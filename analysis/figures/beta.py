"""The arbitration figure: the robot's share of control over a trial."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from scipy import stats

from analysis.figures.style import FigureError, colour, label, phase_title, subplots
from analysis.figures.tables import ordered, phase_conditions, require, with_trial_info
from analysis.load import Run
from analysis.schema import BASELINE


def beta_figure(
    data: Run | tuple[pd.DataFrame, pd.DataFrame],
    time: str = "normalized",
    bins: int = 40,
    bin_s: float = 0.5,
) -> Figure:
    """The robot's share of control over a trial per assisted condition, in each phase.

    Args:
        data: The run, or ``(steps, trials)`` (steps need ``participant``,
            ``trial_id``, ``t`` [s] and ``beta``).
        time: ``"normalized"`` (trial start to end) or ``"seconds"``.
        bins: Bins of normalized time.
        bin_s: Bin width in seconds for ``time="seconds"`` [s].

    Returns:
        One panel per phase with assisted trials: mean beta over trials, and
        its 95 % CI, per condition.

    Raises:
        FigureError: If no assisted trial has steps, or ``time`` is unknown.
    """
    if time not in ("normalized", "seconds"):
        raise FigureError(f"time must be 'normalized' or 'seconds', got {time!r}")
    if isinstance(data, Run):
        steps = data.step_table(["t", "beta"])
        trials = data.trials
    else:
        steps, trials = data
    require(steps, ["participant", "trial_id", "t", "beta"], "steps")
    require(trials, ["participant", "trial_id", "phase", "condition"], "trials")
    assisted = trials[trials["condition"].astype(str) != BASELINE]
    frame = with_trial_info(steps, assisted, ["phase", "condition"])
    if frame.empty:
        raise FigureError("no assisted trial has steps")
    key = [frame["participant"], frame["trial_id"]]
    t = frame["t"].to_numpy(dtype=float)
    t0 = frame.groupby(key)["t"].transform("min").to_numpy(dtype=float)
    if time == "normalized":
        t1 = frame.groupby(key)["t"].transform("max").to_numpy(dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(t1 > t0, (t - t0) / (t1 - t0), 0.0)
        frame["bin"] = np.minimum((s * bins).astype(int), bins - 1)
        centre: np.ndarray = (np.arange(bins) + 0.5) / bins
        xlabel = "time in the trial [share of its duration]"
    else:
        frame["bin"] = ((t - t0) / bin_s).astype(int)
        centre = (np.arange(int(frame["bin"].max()) + 1) + 0.5) * bin_s
        xlabel = "time since the trial's start [s]"
    per_trial = frame.groupby(["phase", "condition", "participant", "trial_id", "bin"])[
        "beta"
    ].mean()
    phases = ordered(frame["phase"], list(data.phases) if isinstance(data, Run) else [])
    fig, axes = subplots(
        1,
        len(phases),
        figsize=(1.0 + 3.4 * len(phases), 3.2),
        sharey=True,
        squeeze=False,
    )
    for ax, phase in zip(axes[0], phases, strict=True):
        conds = phase_conditions(data if isinstance(data, Run) else trials, trials, phase)
        for cond in [c for c in conds if c != BASELINE]:
            try:
                sub = per_trial.loc[(phase, cond)]
            except KeyError:
                continue
            grouped = sub.groupby(level="bin")
            n = grouped.count()
            mu = grouped.mean()
            sd = grouped.std(ddof=1)
            half = stats.t.ppf(0.975, np.maximum(n - 1, 1)) * sd / np.sqrt(n)
            keep = n >= (2 if time == "seconds" else 1)
            x = centre[mu.index.to_numpy()[keep.to_numpy()]]
            m = mu[keep].to_numpy(dtype=float)
            band = np.nan_to_num(half[keep].to_numpy(dtype=float))
            ax.plot(x, m, color=colour(cond), lw=1.8, label=f"{label(cond)} ({n.max()} trials)")
            ax.fill_between(x, m - band, m + band, color=colour(cond), alpha=0.18, lw=0)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel(xlabel)
        ax.set_title(phase_title(phase))
        ax.legend(frameon=False, fontsize=8, loc="lower right")
    axes[0][0].set_ylabel(r"robot's share of control $\beta$ [-]")
    fig.suptitle("Arbitration over a trial (mean and 95 % CI over trials)", fontsize=10)
    return fig
