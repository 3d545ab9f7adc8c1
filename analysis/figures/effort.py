"""The effort figure: effort per condition in each phase, with significance brackets."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from analysis.figures.marks import (
    SignificanceMark,
    SignificanceTest,
    bracket,
    significance_marks,
    stars,
)
from analysis.figures.style import FigureError, colour, label, phase_title, subplots
from analysis.figures.tables import participant_means, phase_conditions, phases_of, trials_of
from analysis.load import Run

_BOX_WIDTH = 0.5


def effort_figure(
    data: Run | pd.DataFrame,
    tests: Iterable[SignificanceMark | SignificanceTest] = (),
    phases: Sequence[str] | None = None,
) -> Figure:
    """Human effort per condition in each phase: boxes, paired lines, significance.

    Args:
        data: The run, or its trials table.
        tests: Comparisons to mark (see :func:`significance_marks`); each draws
            a bracket with ``*`` (p < .05), ``**`` (< .01), ``***`` (< .001) or
            ``n.s.``, from the corrected p value.
        phases: Phases to draw (default: every phase with two or more conditions).

    Returns:
        One panel per phase.

    Raises:
        FigureError: If the trials table lacks columns or no phase is left.
    """
    trials = trials_of(data)
    means = participant_means(trials)
    if phases is None:
        phases = [p for p in phases_of(data, trials) if len(phase_conditions(data, trials, p)) >= 2]
    phases = [p for p in phases if (means["phase"] == p).any()]
    if not phases:
        raise FigureError("no phase to draw effort for")
    marks = significance_marks(tests, trials["condition"].astype(str).unique())
    widths = [max(2, len(phase_conditions(data, trials, p))) for p in phases]
    fig, axes = subplots(
        1,
        len(phases),
        figsize=(1.2 + 1.5 * sum(widths), 3.8),
        sharey=True,
        gridspec_kw={"width_ratios": widths},
        squeeze=False,
    )
    top = float(np.nanmax(means["effort"])) if means["effort"].notna().any() else 1.0
    ceiling = top * 1.08
    for ax, phase in zip(axes[0], phases, strict=True):
        conds = phase_conditions(data, trials, phase)
        table = means[means["phase"] == phase].pivot(
            index="participant", columns="condition", values="effort"
        )
        table = table.reindex(columns=conds)
        x = np.arange(len(conds), dtype=float)
        for _, row in table.iterrows():  # one participant
            ax.plot(x, row.to_numpy(dtype=float), color="0.55", lw=0.8, alpha=0.7, zorder=1)
        for i, cond in enumerate(conds):
            values = table[cond].to_numpy(dtype=float)
            values = values[np.isfinite(values)]
            if values.size == 0:
                continue
            box = ax.boxplot(
                [values],
                positions=[x[i]],
                widths=_BOX_WIDTH,
                patch_artist=True,
                showfliers=False,
                medianprops={"color": "black"},
            )
            for patch in box["boxes"]:
                patch.set(facecolor=colour(cond), alpha=0.55, edgecolor="black")
            jitter = np.linspace(-0.06, 0.06, values.size) if values.size > 1 else [0.0]
            ax.scatter(x[i] + np.asarray(jitter), values, s=12, color=colour(cond), zorder=3)
        level = top * 1.05
        step = max(top, 0.1) * 0.09
        here = [m for m in marks if m[0] in ("", phase) and m[1] in conds and m[2] in conds]
        here.sort(key=lambda m: abs(conds.index(m[1]) - conds.index(m[2])))  # short ones low
        for _, a, b, p in here:
            bracket(ax, x[conds.index(a)], x[conds.index(b)], level, step * 0.3, stars(p))
            level += step
            ceiling = max(ceiling, level + 0.2 * step)
        ax.set_xticks(x, [label(c) for c in conds])
        ax.set_xlim(-0.6, len(conds) - 0.4)
        ax.set_title(phase_title(phase))
        ax.grid(axis="y", color="0.9", lw=0.6)
        ax.set_axisbelow(True)
    axes[0][0].set_ylim(0, ceiling)  # shared: room for every panel's brackets
    axes[0][0].set_ylabel("human effort [-]\n(input time / noassist time)")
    fig.suptitle("Human effort per condition (grey lines: one participant)", fontsize=10)
    return fig
