from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure
from support.smoke_run import write_study_run, write_tiny_run

from analysis.figures import (
    COLOURS,
    FigureError,
    beta_figure,
    effort_figure,
    learning_curve_figure,
    likert_counts,
    likert_figure,
    mean_ci,
    significance_marks,
    study_figures,
    trajectory_figure,
)
from analysis.hypotheses import evaluate
from analysis.load import Run, load
from analysis.stats import TestResult


@pytest.fixture(scope="module")
def smoke(smoke_run: Path) -> Run:
    return load(smoke_run)


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> Run:
    return load(write_study_run(tmp_path_factory.mktemp("study") / "run"))


@pytest.fixture()
def tiny(tmp_path: Path) -> Run:
    return load(write_tiny_run(tmp_path / "tiny"))


@pytest.fixture(autouse=True)
def _close_figures() -> None:
    yield
    plt.close("all")


def _texts(fig: Figure) -> list[str]:
    out = [t.get_text() for t in fig.texts]
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        out += [t.get_text() for t in ax.texts]
        out += [t.get_text() for t in ax.get_xticklabels() + ax.get_yticklabels()]
    return out


def _visible_axes(fig: Figure) -> list[plt.Axes]:
    return [ax for ax in fig.axes if ax.get_visible()]


# ---------------------------------------------------------------- significance


def _result(
    conditions: tuple[str, str] | None,
    p_corrected: float | None,
    p: float = 0.5,
    phase: str | None = None,
    reference_phase: str | None = None,
) -> TestResult:
    return TestResult(
        test="paired t-test",
        comparison="made up: the brackets never read the wording",
        statistic=1.0,
        df=(5.0,),
        p=p,
        p_corrected=p_corrected,
        effect="dz",
        effect_size=0.5,
        n=6,
        verdict="",
        report="",
        phase=phase,
        conditions=conditions,
        reference_phase=reference_phase,
    )


@pytest.mark.parametrize(
    ("fields", "mark"),
    [
        ({"phase": "known", "reference_phase": "known"}, ("known", "sari", "bayes", 0.01)),
        ({"phase": "revisit"}, ("revisit", "sari", "bayes", 0.01)),
        ({}, ("", "sari", "bayes", 0.01)),
    ],
)
def test_a_test_result_names_its_phase_and_conditions(fields: dict, mark: tuple) -> None:
    assert significance_marks([_result(("sari", "bayes"), 0.01, **fields)], COLOURS) == [mark]


@pytest.mark.parametrize(
    ("conditions", "fields"),
    [
        (("sari", "noassist"), {"phase": "known", "reference_phase": "known_demos"}),
        (None, {"phase": "learn"}),  # an omnibus test or a trend compares no two conditions
        (("sari", "elsewhere"), {}),  # a condition the run does not have
    ],
)
def test_comparisons_that_fit_no_panel_are_left_out(
    conditions: tuple[str, str] | None, fields: dict
) -> None:
    assert significance_marks([_result(conditions, 0.01, **fields)], COLOURS) == []


def test_the_raw_p_stands_in_until_holm_ran_and_tuples_pass_through() -> None:
    marks = significance_marks([_result(("sari", "bayes"), None, p=0.2), ("learn", "a", "b", 0.3)])
    assert marks == [("", "sari", "bayes", 0.2), ("learn", "a", "b", 0.3)]


def test_the_hypotheses_mark_their_same_phase_comparisons(study: Run) -> None:
    from dataclasses import replace

    from analysis.plan import AnalysisPlan, default_plan

    n = len(study.participants)  # fewer than the default plan's minimum
    plan = AnalysisPlan(tuple(replace(h, min_complete=n) for h in default_plan().hypotheses))
    results = evaluate(study.trials, study.survey, plan=plan)
    h1, h2, h3 = (significance_marks(r.tests, study.conditions) for r in results[:3])
    assert [m[:3] for m in h1] == [("known", "sari", "bayes")]
    assert h2 == []
    assert [m[:3] for m in h3] == [
        ("revisit", "sari_all", "sari_task"),
        ("revisit", "sari_all", "noassist"),
        ("revisit", "sari_task", "noassist"),
    ]


def test_importing_the_figures_leaves_the_backend_and_pyplot_alone() -> None:
    code = (  # (pingouin, under analysis.report, imports pyplot, but picks no backend)
        "import sys, matplotlib; import analysis.figures;"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported';"
        "import analysis.report; fig = analysis.figures.study_figures;"
        "print(matplotlib.rcParams._get_backend_or_none())"
    )
    env = {**os.environ, "MPLBACKEND": ""}
    env.pop("MPLBACKEND")
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    assert out.stdout.strip() == "None"


def test_mean_ci_is_the_student_t_interval() -> None:
    mean, half = mean_ci(np.array([1.0, 2.0, 3.0, np.nan]))
    assert mean == pytest.approx(2.0)
    assert half == pytest.approx(4.302652729911275 * 1.0 / np.sqrt(3), rel=1e-9)
    assert np.isnan(mean_ci(np.array([1.0]))[1])


# ---------------------------------------------------------------- effort


def test_effort_figure_has_a_panel_per_phase_and_the_marks_of_the_tests(study: Run) -> None:
    tests = [("known", "bayes", "sari", 0.0004), ("revisit", "sari_task", "sari_all", 0.4)]
    fig = effort_figure(study, tests)
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["Known tasks", "New tasks", "Revisited tasks"]
    texts = _texts(fig)
    assert "*** (p < .001)" in texts
    assert "n.s. (p = .400)" in texts
    assert any("human effort [-]" in t for t in texts)
    known = fig.axes[0]
    assert [t.get_text() for t in known.get_xticklabels()] == ["bayes", "sari"]
    # One paired line per participant in every panel, under the boxes.
    grey = [ln for ln in known.lines if ln.get_color() == "0.55"]
    assert len(grey) == len(study.participants)
    top = max(t.get_position()[1] for t in known.texts)
    assert known.get_ylim()[1] > top  # the bracket lies inside the axes


def test_effort_figure_draws_the_given_phases_only(study: Run) -> None:
    fig = effort_figure(study, phases=["known_demos", "known"])
    assert [ax.get_title() for ax in fig.axes] == ["Demonstrations (known tasks)", "Known tasks"]


def test_effort_figure_from_a_bare_trials_table(tiny: Run) -> None:
    fig = effort_figure(tiny.trials)
    assert [ax.get_title() for ax in fig.axes] == ["Known tasks", "New tasks"]


def test_effort_figure_without_a_phase_to_draw_is_an_error(tiny: Run) -> None:
    with pytest.raises(FigureError, match="no phase"):
        effort_figure(tiny, phases=["nowhere"])


# ---------------------------------------------------------------- learning curve


def test_learning_curve_marks_retraining_after_trials_3_and_6(study: Run) -> None:
    fig = learning_curve_figure(study)
    assert [ax.get_title() for ax in fig.axes] == ["task: cup", "task: drawer"]
    for ax in fig.axes:
        vertical = sorted(
            ln.get_xdata()[0]
            for ln in ax.lines
            if ln.get_linestyle() == "--" and len(set(ln.get_xdata())) == 1
        )
        assert vertical == [3.5, 6.5]
        assert ax.get_xlim() == (0.5, 9.5)
        assert ax.get_xlabel() == "trial of the task [-]"
    ours = [ln for ln in fig.axes[0].lines if ln.get_label() == "sari"][0]
    assert list(ours.get_xdata().round()) == list(range(1, 10))
    # The mean over participants of the first repetition, by hand.
    trials = study.trials
    first = trials[(trials.phase == "learn") & (trials.task == "cup")]
    first = first[(first.condition == "sari") & (first.repetition == 0)]
    assert ours.get_ydata()[0] == pytest.approx(
        first.groupby("participant")["effort"].mean().mean()
    )


def test_learning_curve_retraining_can_be_given(study: Run) -> None:
    fig = learning_curve_figure(study.trials, retrain_every=0)
    assert not [ln for ln in fig.axes[0].lines if ln.get_linestyle() == "--"]


def test_learning_curve_of_a_missing_phase_is_an_error(study: Run) -> None:
    with pytest.raises(FigureError, match="no trials in phase 'practice'"):
        learning_curve_figure(study, phase="practice")


# ---------------------------------------------------------------- beta and paths


def test_beta_figure_has_a_line_per_assisted_condition_in_each_phase(smoke: Run) -> None:
    fig = beta_figure(smoke)
    assert [ax.get_title() for ax in fig.axes] == ["Known tasks", "New tasks", "Revisited tasks"]
    labels = [[ln.get_label().rsplit(" (", 1)[0] for ln in ax.lines] for ax in fig.axes]
    assert labels == [["bayes", "sari"], ["sari"], ["sari_task", "sari_all"]]
    for ax in fig.axes:
        assert ax.get_ylim() == (-0.02, 1.02)
        for line in ax.lines:
            y = np.asarray(line.get_ydata(), dtype=float)
            assert np.all((y >= 0.0) & (y <= 1.0))


def test_beta_figure_in_seconds_and_from_tables(smoke: Run) -> None:
    fig = beta_figure((smoke.steps, smoke.trials), time="seconds")
    assert fig.axes[0].get_xlabel() == "time since the trial's start [s]"
    with pytest.raises(FigureError, match="time must be"):
        beta_figure(smoke, time="minutes")


def test_trajectory_figure_has_a_panel_per_task_and_marks_the_targets(smoke: Run) -> None:
    fig = trajectory_figure(smoke)
    axes = _visible_axes(fig)
    assert [ax.get_title() for ax in axes] == [f"task: {t}" for t in smoke.tasks]
    for ax, task in zip(axes, smoke.tasks, strict=True):
        assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "y [m]")
        target = smoke.trials.loc[smoke.trials.task == task, ["target_x", "target_y"]]
        marked = np.concatenate([c.get_offsets() for c in ax.collections])
        assert np.allclose(marked[0], target.to_numpy(dtype=float)[0], atol=1e-3)
        colours = {ln.get_color() for ln in ax.lines}
        expected = {COLOURS[c] for c in smoke.trials.loc[smoke.trials.task == task, "condition"]}
        assert colours == expected


# ---------------------------------------------------------------- Likert


def test_likert_counts_are_shares_per_scale() -> None:
    survey = pd.DataFrame({"scale": ["a", "a", "b", "b"], "value": [1.0, 7.0, 4.0, 4.0]})
    shares = likert_counts(survey, scales=["b", "a"])
    assert list(shares.index) == ["b", "a"]
    assert shares.loc["a", 1] == 0.5 and shares.loc["a", 7] == 0.5 and shares.loc["b", 4] == 1.0
    with pytest.raises(FigureError, match=r"whole numbers in 1\.\.7"):
        likert_counts(pd.DataFrame({"scale": ["a"], "value": [9.0]}))


def test_likert_figure_diverges_around_the_neutral_answer(tiny: Run) -> None:
    fig = likert_figure(tiny)
    ax = fig.axes[0]
    assert "synthetic" in ax.get_title()
    assert [t.get_text() for t in ax.get_yticklabels()] == ["recognize", "prefer"]
    # recognize: answers 6 and 2 -> half right of zero, half left; prefer: 4 (split) and 7.
    bars = {}
    for patch in ax.patches:
        if patch.get_width() > 0:
            y = round(patch.get_y() + patch.get_height() / 2)
            bars.setdefault(y, []).append((patch.get_x(), patch.get_x() + patch.get_width()))
    recognize, prefer = bars[1], bars[0]
    assert min(x0 for x0, _ in recognize) == pytest.approx(-50.0)
    assert max(x1 for _, x1 in recognize) == pytest.approx(50.0)
    assert min(x0 for x0, _ in prefer) == pytest.approx(-25.0)
    assert max(x1 for _, x1 in prefer) == pytest.approx(75.0)


def test_likert_figure_without_answers_is_an_error(tmp_path: Path) -> None:
    run = load(write_tiny_run(tmp_path / "tiny", survey=False))
    with pytest.raises(FigureError, match="no survey answers"):
        likert_figure(run)


# ---------------------------------------------------------------- all of them


def test_study_figures_draws_every_figure_of_the_smoke_run(smoke: Run, tmp_path: Path) -> None:
    figures = study_figures(smoke)
    assert set(figures) == {"effort", "learning-curve", "beta", "trajectories", "likert"}
    for name, fig in figures.items():
        path = tmp_path / f"{name}.png"
        fig.savefig(path, dpi=60)
        assert path.stat().st_size > 5_000
