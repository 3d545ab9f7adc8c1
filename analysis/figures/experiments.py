"""Figures of the simulation experiments (paper Fig. 6-9), drawn from their JSON tables.

Every function takes the table written by ``sari experiment`` and returns a
:class:`~matplotlib.figure.Figure`; :func:`analysis.figures.save` writes it as PNG.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from analysis.errors import AnalysisError
from analysis.figures.style import COLOURS, LABELS, subplots


def _require(table: Mapping[str, Any], *keys: str) -> None:
    missing = [k for k in keys if k not in table]
    if missing:
        raise AnalysisError(f"experiment table lacks {', '.join(missing)}")


def recognition_figure(table: Mapping[str, Any]) -> Figure:
    """Final distance to the goal after the person lets go, by number of demonstrations."""
    _require(table, "final_error_m")
    err = table["final_error_m"]
    demos = sorted(err["sari"], key=int)
    fig, ax = subplots(1, 1, figsize=(4.5, 3.4))
    width = 0.38
    x = np.arange(len(demos))
    per_seed = table.get("per_seed", [])
    for i, name in enumerate(("dagger", "sari")):
        values = [100 * err[name][d] for d in demos]
        ax.bar(x + (i - 0.5) * width, values, width, color=COLOURS[name], label=LABELS[name])
        for j, d in enumerate(demos):  # one dot per seed
            seeds = [100 * float(np.mean(s[name][d])) for s in per_seed]
            ax.scatter(
                np.full(len(seeds), x[j] + (i - 0.5) * width), seeds, s=10, color="black", zorder=3
            )
    ax.set_xticks(x, [f"{d} demos" for d in demos])
    ax.set_ylabel("final distance to goal [cm]")
    ax.set_title("Recognition: lead 0.5 s, then the robot alone")
    ax.legend(frameon=False)
    return fig


def return_figure(table: Mapping[str, Any]) -> Figure:
    """Beta over one trial of a seen skill, learned discriminator vs MC dropout."""
    _require(table, "beta", "mean_beta")
    dt = float(table.get("dt", 0.02))
    fig, ax = subplots(1, 1, figsize=(5.0, 3.2))
    for name in ("sari", "dropout"):
        beta = np.asarray(table["beta"][name], dtype=float)
        t = dt * np.arange(1, len(beta) + 1)
        label = f"{LABELS[name]} (mean over seeds {table['mean_beta'][name]:.2f})"
        ax.plot(t, beta, color=COLOURS[name], label=label, lw=1.8)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"robot's share of control $\beta$ [-]")
    ax.set_title("Return: lifting a glass seen 5 times")
    ax.legend(frameon=False, loc="lower right")
    return fig


def new_tasks_figure(table: Mapping[str, Any]) -> Figure:
    """Effort and success on the seen and the new task over the participant's noise."""
    _require(table, "effort", "success", "sigmas")
    sig = [str(s) for s in table["sigmas"]]
    xs = np.array(table["sigmas"], dtype=float)
    fig, axes = subplots(1, 2, figsize=(8.0, 3.3), sharey=True)
    for ax, key, title in zip(
        axes, ("seen", "new"), ("seen task (drawer)", "new task (soup can)"), strict=True
    ):
        # the sweep: the seen task of Fig. 9, the new task of the extension
        part = ("fig9" if key == "seen" else "extension") if "fig9" in table["effort"] else None
        effort = table["effort"][part] if part else table["effort"]
        success = table["success"][part] if part else table["success"]
        for name in ("noassist", "sari"):
            eff = [effort[key][name][s] for s in sig]
            win = [success[key][name][s] for s in sig]
            ax.plot(xs, eff, "o-", color=COLOURS[name], label=LABELS[name], lw=1.8)
            for x, e, w in zip(xs, eff, win, strict=True):
                if w < 1.0:
                    ax.annotate(
                        f"{100 * w:.0f}%",
                        (x, e),
                        textcoords="offset points",
                        xytext=(0, 6),
                        fontsize=7,
                    )
        ax.set_title(title)
        ax.set_xlabel(r"joystick noise $\sigma$ [full deflection]")
        ax.set_ylim(bottom=0)
    axes[0].set_ylabel("human effort [-]")
    axes[0].legend(frameon=False)
    fig.suptitle("New tasks and noisy humans (labels: success rate when below 100 %)", fontsize=9)
    return fig


FIGURES: Mapping[str, Any] = {
    "recognition": recognition_figure,
    "return": return_figure,
    "new-tasks": new_tasks_figure,
}


def experiment_figure(table: Mapping[str, Any]) -> Figure:
    """The figure of whichever experiment ``table`` holds."""
    _require(table, "experiment")
    try:
        return FIGURES[table["experiment"]](table)
    except KeyError:
        raise AnalysisError(f"no figure for experiment {table['experiment']!r}") from None
