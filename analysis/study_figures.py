"""Figures of the user study (DESIGN §7, §10), drawn from a loaded run.

Every function takes the :class:`~analysis.load.Run` (or the tables it needs)
and returns a matplotlib figure (Agg backend); :func:`analysis.figures.save`
writes one as PNG. Colours are the Okabe-Ito colour-blind safe palette of
:mod:`analysis.figures`, extended by the two revisit conditions; axes carry units.

- :func:`effort_figure`: effort per condition in each phase, boxes over
  participants, one line per participant, significance brackets from tests.
- :func:`learning_curve_figure`: effort over the repetitions of the learn
  phase, per task, mean and 95 % CI over participants, retraining marked.
- :func:`beta_figure`: the robot's share of control over a trial.
- :func:`trajectory_figure`: top-down end-effector paths per task.
- :func:`likert_figure`: diverging stacked bars of the questionnaire.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Protocol

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from scipy import stats  # noqa: E402

from analysis.errors import AnalysisError  # noqa: E402
from analysis.figures import COLOURS as _EXPERIMENT_COLOURS  # noqa: E402
from analysis.figures import LABELS as _EXPERIMENT_LABELS  # noqa: E402
from analysis.load import BASELINE, Run  # noqa: E402

COLOURS: Mapping[str, str] = {
    **_EXPERIMENT_COLOURS,
    "sari_task": "#56B4E9",
    "sari_all": "#CC79A7",
}
"""Colour of each condition (Okabe-Ito)."""

LABELS: Mapping[str, str] = {
    **_EXPERIMENT_LABELS,
    "sari_task": "Ours (task)",
    "sari_all": "Ours (all)",
}
"""Name of each condition in words."""

PHASE_TITLES: Mapping[str, str] = {
    "known_demos": "Demonstrations (known tasks)",
    "known": "Known tasks",
    "learn": "New tasks",
    "revisit": "Revisited tasks",
}
"""Title of each phase of the paper's protocol."""

LIKERT_COLOURS: tuple[str, ...] = (
    "#D55E00",
    "#E69F00",
    "#F3C98B",
    "#D0D0D0",
    "#A8D5F2",
    "#56B4E9",
    "#0072B2",
)
"""Colours of a 7-point scale, disagree (Okabe-Ito vermillion) to agree (blue)."""

_OTHER = "#000000"
_BOX_WIDTH = 0.5


class SignificanceTest(Protocol):
    """What :func:`effort_figure` reads of a test result (``analysis.stats.TestResult``)."""

    @property
    def comparison(self) -> str:
        """What was compared, in words."""

    @property
    def p(self) -> float:
        """Raw p value."""

    @property
    def p_corrected(self) -> float | None:
        """Holm-corrected p value (None before the correction)."""

    @property
    def extra(self) -> Mapping[str, Any]:
        """Further numbers and names."""


SignificanceMark = tuple[str, str, str, float]
"""``(phase, condition_a, condition_b, p_corrected)``: one bracket of :func:`effort_figure`."""


class FigureError(AnalysisError, ValueError):
    """A figure cannot be drawn from the given tables (no data, missing columns...)."""


# ---------------------------------------------------------------- helpers


def colour(condition: str) -> str:
    """Colour of a condition (black for one the palette does not know)."""
    return COLOURS.get(condition, _OTHER)


def label(condition: str) -> str:
    """Name of a condition in words (the condition itself if unknown)."""
    return LABELS.get(condition, condition)


def phase_title(phase: str) -> str:
    """Title of a phase in words."""
    return PHASE_TITLES.get(phase, phase.replace("_", " ").capitalize())


def _trials(data: Run | pd.DataFrame) -> pd.DataFrame:
    return data.trials if isinstance(data, Run) else data


def _require(table: pd.DataFrame, columns: Iterable[str], what: str) -> None:
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise FigureError(f"the {what} table lacks columns {missing}")
    if table.empty:
        raise FigureError(f"the {what} table is empty")


def _ordered(values: Iterable[Any], preferred: Sequence[str] = ()) -> list[str]:
    """Distinct values, those in ``preferred`` first in its order, then by appearance."""
    seen = list(dict.fromkeys(str(v) for v in values))
    return [v for v in preferred if v in seen] + [v for v in seen if v not in preferred]


def _phase_conditions(data: Run | pd.DataFrame, trials: pd.DataFrame, phase: str) -> list[str]:
    preferred: list[str] = []
    if isinstance(data, Run):
        for entry in data.protocol.get("phases", []):
            if entry.get("name") == phase:
                preferred = [str(c) for c in entry.get("conditions", [])]
    return _ordered(trials.loc[trials["phase"] == phase, "condition"], preferred)


def _phases(data: Run | pd.DataFrame, trials: pd.DataFrame) -> list[str]:
    return list(data.phases) if isinstance(data, Run) else _ordered(trials["phase"])


def mean_ci(values: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """Mean and half-width of its Student-t confidence interval, NaN ignored.

    Args:
        values: Samples.
        level: Confidence level.

    Returns:
        ``(mean, half_width)``; the half width is NaN with fewer than two samples.
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan, math.nan
    if x.size == 1:
        return float(x[0]), math.nan
    sem = float(np.std(x, ddof=1)) / math.sqrt(x.size)
    return float(np.mean(x)), float(stats.t.ppf(0.5 + level / 2, x.size - 1)) * sem


def _stars(p: float) -> str:
    if not math.isfinite(p):
        return "n/a"
    stars = "***" if p < 0.001 else "**" if p < 0.01 else "*" if p < 0.05 else "n.s."
    shown = "p < .001" if p < 0.001 else f"p = {p:.3f}".replace("0.", ".", 1)
    return f"{stars} ({shown})"


_COMPARISON = re.compile(
    r"^(?:[\w ]+:\s*)?(?P<a>[A-Za-z][\w-]*)(?:\s+\((?P<pa>[\w-]+)\))?"
    r"\s+(?:vs\.?|versus)\s+(?P<b>[A-Za-z][\w-]*)(?:\s+\((?P<pb>[\w-]+)\))?(?:$|[,;\s])"
)


def _parse_comparison(text: str) -> tuple[str, str, str] | None:
    """``(phase, a, b)`` of ``"effort: a vs b (phase)"`` or ``"a (phase) vs b (phase)"``."""
    found = _COMPARISON.match(text.strip())
    if found is None:
        return None
    pa, pb = found["pa"], found["pb"]
    if pa and pb and pa != pb:
        return None  # a comparison across phases has no place in one panel
    return (pa or pb or "", found["a"], found["b"])


def significance_marks(
    tests: Iterable[SignificanceMark | SignificanceTest],
    conditions: Iterable[str] = (),
) -> list[SignificanceMark]:
    """Turn test results into ``(phase, condition_a, condition_b, p_corrected)`` marks.

    A test result names its phase and conditions in ``comparison``, as
    :mod:`analysis.hypotheses` words it (``"effort: sari vs bayes (known), margin
    0.1"``, ``"effort: sari_all (revisit) vs noassist (revisit)"``), or in
    ``extra["phase"]`` and ``extra["conditions"]``. A comparison across two phases
    is left out; one that names no phase is drawn in every phase holding both
    conditions (phase ``""``). The Holm-corrected p value is used where known.

    Args:
        tests: Tuples or ``TestResult`` records.
        conditions: Known condition names; tests of other names are left out.

    Returns:
        The marks.
    """
    known = set(conditions)
    marks: list[SignificanceMark] = []
    for test in tests:
        if isinstance(test, tuple):
            phase, a, b, p = test
            marks.append((str(phase), str(a), str(b), float(p)))
            continue
        extra = dict(test.extra or {})
        pair = extra.get("conditions")
        parsed: tuple[str, str, str] | None = None
        if isinstance(pair, list | tuple) and len(pair) == 2:
            parsed = (str(extra.get("phase") or ""), str(pair[0]), str(pair[1]))
        else:
            parsed = _parse_comparison(str(test.comparison))
        if parsed is None or (known and not {parsed[1], parsed[2]} <= known):
            continue
        corrected = test.p_corrected
        marks.append((*parsed, float(test.p if corrected is None else corrected)))
    return marks


def _bracket(ax: Axes, x0: float, x1: float, y: float, height: float, text: str) -> None:
    ax.plot([x0, x0, x1, x1], [y, y + height, y + height, y], color="black", lw=0.9)
    ax.text((x0 + x1) / 2, y + height, text, ha="center", va="bottom", fontsize=8)


# ---------------------------------------------------------------- effort


def participant_means(trials: pd.DataFrame, value: str = "effort") -> pd.DataFrame:
    """Mean of ``value`` per participant, phase and condition (NaN ignored).

    Args:
        trials: The trials table.
        value: The column to average.

    Returns:
        Columns ``participant``, ``phase``, ``condition`` and ``value``.
    """
    _require(trials, ["participant", "phase", "condition", value], "trials")
    frame = trials[["participant", "phase", "condition"]].astype(str)
    frame[value] = pd.to_numeric(trials[value], errors="coerce").astype(float)
    return (
        frame.groupby(["participant", "phase", "condition"], sort=False)[value].mean().reset_index()
    )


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
    trials = _trials(data)
    means = participant_means(trials)
    if phases is None:
        phases = [p for p in _phases(data, trials) if len(_phase_conditions(data, trials, p)) >= 2]
    phases = [p for p in phases if (means["phase"] == p).any()]
    if not phases:
        raise FigureError("no phase to draw effort for")
    marks = significance_marks(tests, trials["condition"].astype(str).unique())
    widths = [max(2, len(_phase_conditions(data, trials, p))) for p in phases]
    fig, axes = plt.subplots(
        1,
        len(phases),
        figsize=(1.2 + 1.5 * sum(widths), 3.8),
        sharey=True,
        constrained_layout=True,
        gridspec_kw={"width_ratios": widths},
        squeeze=False,
    )
    top = float(np.nanmax(means["effort"])) if means["effort"].notna().any() else 1.0
    ceiling = top * 1.08
    for ax, phase in zip(axes[0], phases, strict=True):
        conds = _phase_conditions(data, trials, phase)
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
            _bracket(ax, x[conds.index(a)], x[conds.index(b)], level, step * 0.3, _stars(p))
            level += step
            ceiling = max(ceiling, level + 0.2 * step)
        ax.set_xticks(x, [label(c) for c in conds])
        ax.set_xlim(-0.6, len(conds) - 0.4)
        ax.set_title(phase_title(phase))
        ax.grid(axis="y", color="0.9", lw=0.6)
        ax.set_axisbelow(True)
    axes[0][0].set_ylim(0, ceiling)  # shared: room for every panel's brackets
    axes[0][0].set_ylabel("human effort [-]\n(input time / No-Assist time)")
    fig.suptitle("Human effort per condition (grey lines: one participant)", fontsize=10)
    return fig


# ---------------------------------------------------------------- learning curve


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
    trials = _trials(data)
    _require(trials, ["participant", "phase", "task", "condition", value], "trials")
    rows = trials[trials["phase"] == phase].copy()
    if rows.empty:
        raise FigureError(f"no trials in phase {phase!r}")
    if "repetition" not in rows.columns:
        rows["repetition"] = rows.groupby(["participant", "task", "condition"]).cumcount()
    rows["n"] = rows["repetition"].astype(int) + 1
    rows[value] = pd.to_numeric(rows[value], errors="coerce").astype(float)
    every = _retrain_every(data, phase) if retrain_every is None else retrain_every
    tasks = _ordered(rows["task"])
    conds = _phase_conditions(data, trials, phase)
    n_max = int(rows["n"].max())
    fig, axes = plt.subplots(
        1,
        len(tasks),
        figsize=(1.0 + 3.6 * len(tasks), 3.4),
        sharey=True,
        constrained_layout=True,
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
            ax.plot(x, mu_a, "o-", color=colour(cond), label=label(cond), lw=1.6, ms=4)
            ok = np.isfinite(half_a)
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
        ax.set_ylim(bottom=0)
        ax.grid(axis="y", color="0.9", lw=0.6)
    axes[0][0].set_ylabel("human effort [-]" if value == "effort" else value)
    axes[0][0].legend(frameon=False, fontsize=8, loc="best")
    fig.suptitle(
        f"{phase_title(phase)}: effort over repetitions (mean and 95 % CI over participants)",
        fontsize=10,
    )
    return fig


# ---------------------------------------------------------------- beta


def _with_trial_info(steps: pd.DataFrame, trials: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    info = trials[["participant", "trial_id", *columns]].astype({"participant": str})
    frame = steps.astype({"participant": str, "trial_id": str})
    return frame.merge(info.astype({"trial_id": str}), on=["participant", "trial_id"])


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
    _require(steps, ["participant", "trial_id", "t", "beta"], "steps")
    _require(trials, ["participant", "trial_id", "phase", "condition"], "trials")
    assisted = trials[trials["condition"].astype(str) != BASELINE]
    frame = _with_trial_info(steps, assisted, ["phase", "condition"])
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
    phases = _ordered(frame["phase"], list(data.phases) if isinstance(data, Run) else [])
    fig, axes = plt.subplots(
        1,
        len(phases),
        figsize=(1.0 + 3.4 * len(phases), 3.2),
        sharey=True,
        constrained_layout=True,
        squeeze=False,
    )
    for ax, phase in zip(axes[0], phases, strict=True):
        conds = _phase_conditions(data if isinstance(data, Run) else trials, trials, phase)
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


# ---------------------------------------------------------------- trajectories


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
    _require(steps, ["participant", "trial_id", "t", "ee_x", "ee_y"], "steps")
    _require(trials, ["participant", "trial_id", "task", "condition"], "trials")
    frame = _with_trial_info(steps, trials, ["task", "condition"])
    if frame.empty:
        raise FigureError("no steps belong to a trial of the trials table")
    frame = frame.sort_values(["participant", "trial_id", "t"], kind="mergesort")
    tasks = _ordered(frame["task"], list(data.tasks) if isinstance(data, Run) else [])
    conditions = _ordered(frame["condition"], list(COLOURS))
    cols = min(len(tasks), 4)
    rows_n = math.ceil(len(tasks) / cols)
    fig, axes = plt.subplots(
        rows_n, cols, figsize=(0.6 + 3.0 * cols, 0.8 + 2.9 * rows_n),
        constrained_layout=True, squeeze=False,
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


# ---------------------------------------------------------------- Likert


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
    _require(survey, ["scale", "value"], "survey")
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
    counts = counts.reindex(_ordered(frame["scale"], scales))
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
    palette = LIKERT_COLOURS if n_levels == 7 else plt.get_cmap("PuOr")(np.linspace(0, 1, n_levels))
    y = np.arange(len(shares))[::-1]
    fig, ax = plt.subplots(figsize=(7.2, 0.9 + 0.5 * len(shares)), constrained_layout=True)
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


# ---------------------------------------------------------------- all of them


def study_figures(
    run: Run, tests: Iterable[SignificanceMark | SignificanceTest] = ()
) -> dict[str, Figure]:
    """Every study figure the run has the data for, by name.

    Args:
        run: The run.
        tests: Comparisons to mark on the effort figure.

    Returns:
        ``effort``, ``learning-curve`` (with a ``learn`` phase), ``beta``,
        ``trajectories`` and ``likert`` (with survey answers), as far as the run
        allows; a figure whose data are missing is left out.
    """
    makers: dict[str, Any] = {
        "effort": lambda: effort_figure(run, list(tests)),
        "learning-curve": lambda: learning_curve_figure(run),
        "beta": lambda: beta_figure(run),
        "trajectories": lambda: trajectory_figure(run),
        "likert": lambda: likert_figure(run),
    }
    out: dict[str, Figure] = {}
    for name, make in makers.items():
        try:
            out[name] = make()
        except FigureError:
            continue
    return out
