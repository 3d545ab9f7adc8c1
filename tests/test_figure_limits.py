"""Every plotted value lies inside its panel's limits: no trial or interval is cut off."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from support.smoke_run import write_study_run

from analysis.figures import learning_curve_figure, study_figures
from analysis.load import load


@pytest.fixture(autouse=True)
def _close_figures() -> None:
    yield
    plt.close("all")


def _plotted_y(ax: plt.Axes) -> np.ndarray:
    """Every y value the panel draws in data coordinates: lines and error bars."""
    values: list[float] = []
    for line in ax.lines:
        if line.get_transform() is not ax.transData:
            continue  # lines placed in axes coordinates (the retraining marks)
        values += list(np.asarray(line.get_ydata(), dtype=float))
    for coll in ax.collections:
        if isinstance(coll, LineCollection):
            for seg in coll.get_segments():
                values += list(np.asarray(seg)[:, 1])
    out = np.asarray(values, dtype=float)
    return out[np.isfinite(out)]


def _assert_inside(fig: Figure) -> None:
    for ax in fig.axes:
        lo, hi = ax.get_ylim()
        y = _plotted_y(ax)
        assert np.all((y >= min(lo, hi)) & (y <= max(lo, hi))), (ax.get_title(), (lo, hi), y.max())


def _trials(cup: float, drawer_first: float) -> pd.DataFrame:
    """Three participants, 2 tasks, 3 repetitions; the drawer's first trials far above the rest."""
    rows = []
    for p in ("P1", "P2", "P3"):
        for task in ("cup", "drawer"):
            for cond in ("sari", "noassist"):
                for rep in range(3):
                    effort = cup if task == "cup" else 0.3
                    if task == "drawer" and cond == "sari" and rep == 0:
                        effort = drawer_first + 0.01 * int(p[1])
                    rows.append(
                        {
                            "participant": p,
                            "phase": "learn",
                            "task": task,
                            "condition": cond,
                            "repetition": rep,
                            "effort": effort,
                        }
                    )
    return pd.DataFrame(rows)


def test_a_later_panels_high_trials_are_inside_the_shared_axis() -> None:
    # cup is drawn first with efforts near 0.2; the drawer's round-1 trials are near 1
    trials = _trials(cup=0.2, drawer_first=0.99)
    fig = learning_curve_figure(trials, retrain_every=0)
    _assert_inside(fig)
    assert fig.axes[1].get_ylim()[1] > trials["effort"].max()
    # every trial is drawn: its value is among the panel's plotted points
    drawer = trials[trials.task == "drawer"]["effort"].to_numpy()
    y = _plotted_y(fig.axes[1])
    assert all(np.isclose(y, v).any() for v in drawer)


def test_every_study_figure_keeps_its_values_inside_the_limits(tmp_path: Path) -> None:
    run = load(write_study_run(tmp_path / "run"))
    figures = study_figures(run)
    assert "learning-curve" in figures
    for fig in figures.values():
        _assert_inside(fig)
