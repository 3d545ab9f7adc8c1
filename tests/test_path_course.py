"""Path spread and the course of practice and fatigue, read back from trials: values, fits,
intervals; and the named participant variants of a sweep."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from assist.base import NoAssist
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.calibrate.course import GRIDS, CourseTrial, course_trials, fit_course
from study.calibrate.path_spread import PathValues, fit_path_spread, path_values
from study.errors import UsageError
from study.people.config import SimulatedConfig
from study.people.simulated import CONTROL_DT, SimulatedParticipant
from study.people.table import COURSE, SPREADS
from study.people.variation import VARIANTS, time_factor, varies
from study.protocol import load_protocol
from study.studies import expand_grid, new_plan
from study.trial.loop import run_trial
from study.trial.tasks import get_task

PAPER = "protocols/paper.yaml"


# ---------------------------------------------------------------- the path's via point


def _pursuit(start, via, lag: int, steps: int = 200, speed: float = 0.002) -> tuple:
    """Hand positions and commands of a participant aiming from its seen position at ``via``."""
    ee, u = [np.asarray(start, float)], []
    for t in range(steps):
        seen = ee[max(0, t - lag)]
        aim = via - seen
        u.append(0.5 * aim / np.linalg.norm(aim))
        ee.append(ee[-1] + speed * aim / np.linalg.norm(aim))
    return np.array(ee[:-1]), np.array(u)


@pytest.mark.parametrize("style", ["arc", "cautious", "direct"])
def test_the_via_point_of_a_noise_free_pursuit_is_read_exactly(style: str) -> None:
    start, target = np.array([0.3, 0.0, 0.5]), np.array([0.6, 0.2, 0.3])
    side = np.array([-0.2, 0.3, 0.0]) / math.hypot(0.2, 0.3)
    height, lateral = 0.09, -0.025
    if style == "cautious":
        via = target + [0, 0, height]
    else:
        via = 0.5 * (start + target)
        via[2] = 0.5 + height if style == "arc" else via[2]
    via = via + lateral * side
    ee, u = _pursuit(start, via, lag=3)
    v = path_values(ee, u, target, "cup", style, lag=3)
    assert v.lateral == pytest.approx(lateral, abs=1e-9)
    if style == "direct":
        assert math.isnan(v.height)
    else:
        assert v.height == pytest.approx(height, abs=1e-9)


def test_the_via_point_of_a_simulated_trial_is_its_draw(scene: Scene) -> None:
    for style, task, seed in [("arc", "tape", 3), ("cautious", "notepad", 5)]:
        cfg = SimulatedConfig(style=style, speed=0.55, via_sd=0.02, lateral_sd=0.02, delay_cv=0.1)
        person = SimulatedParticipant(cfg)
        result = run_trial(
            scene, get_task(task), person, NoAssist(), SafetyFilter(),
            rng=np.random.default_rng(seed),
        )  # fmt: skip
        lag = math.floor(person.draw.delay / CONTROL_DT)
        v = path_values(result.steps["ee"], result.steps["u_h"], result.target, task, style, lag)
        assert abs(v.height - person.draw.via_height) < 0.01  # noise: a few mm
        assert abs(v.lateral - person.draw.lateral) < 0.01


def test_the_path_spread_is_the_pooled_sd_within_tasks_less_the_reading_error() -> None:
    values = [
        PathValues("a", "arc", h, lat, 0.001, 0.002)
        for h, lat in [(0.10, 0.01), (0.12, -0.01), (0.14, 0.0)]
    ] + [PathValues("b", "direct", float("nan"), lat, float("nan"), 0.002) for lat in (0.03, 0.0)]
    fits = fit_path_spread(values)
    ss_lat, df_lat = 0.0002 + 0.00045, 3
    assert fits["lateral_sd"].value == pytest.approx(math.sqrt(ss_lat / df_lat - 0.002**2))
    low, high = np.sqrt(ss_lat / stats.chi2.ppf([0.975, 0.025], df_lat) - 0.002**2)
    assert (fits["lateral_sd"].low, fits["lateral_sd"].high) == pytest.approx((low, high))
    assert fits["via_sd"].value == pytest.approx(math.sqrt(0.0008 / 2 - 0.001**2))  # arc only


# ---------------------------------------------------------------- practice and fatigue


def _levels(truth: dict, tasks: list[str], sd: float, seed: int) -> list[CourseTrial]:
    rng = np.random.default_rng(seed)
    config = SimulatedConfig(**truth)
    base = {"a": 0.6, "b": 0.45, "c": 0.5}
    plan = course_trials(tasks, [1.0] * len(tasks))
    levels = [
        base[t.task]
        / time_factor(config, t.task_trial, t.session_trial)
        * math.exp(sd * rng.standard_normal())
        for t in plan
    ]
    return course_trials(tasks, levels)


def test_noise_free_levels_give_back_a_truth_on_the_grid() -> None:
    truth = {
        "practice_gain": float(GRIDS["practice_gain"][30]),
        "practice_rate": float(GRIDS["practice_rate"][20]),
        "fatigue_onset": 12.0,
        "fatigue_rate": float(GRIDS["fatigue_rate"][25]),
    }
    fits = fit_course(_levels(truth, ["a", "b"] * 20, sd=0.0, seed=0))
    for name, value in truth.items():
        assert fits[name].value == pytest.approx(value)
        assert fits[name].covers(value) and fits[name].identifiable


def test_without_practice_or_fatigue_the_intervals_hold_zero_and_rate_and_onset_are_open() -> None:
    off = {"practice_gain": 0.0, "fatigue_rate": 0.0}
    fits = fit_course(_levels(off, ["a", "b", "c"] * 12, sd=0.05, seed=1))
    assert fits["practice_gain"].low == 0.0 and fits["fatigue_rate"].low == 0.0
    assert not fits["practice_rate"].identifiable and not fits["fatigue_onset"].identifiable


def test_course_intervals_cover_near_the_nominal_rate_when_the_model_holds() -> None:
    rng = np.random.default_rng(7)
    covered, total = 0, 0
    for seed in range(20):
        truth = {
            "practice_gain": float(rng.uniform(0.1, 0.5)),
            "practice_rate": float(rng.uniform(0.3, 1.0)),
            "fatigue_onset": float(rng.uniform(5, 20)),
            "fatigue_rate": float(rng.uniform(0.002, 0.01)),
        }
        fits = fit_course(_levels(truth, ["a", "b"] * 20, sd=0.08, seed=seed))
        covered += sum(fits[k].covers(v) for k, v in truth.items())
        total += len(truth)
    # 80 intervals at 95 %: fewer than 70 covered has probability < 0.005
    assert covered >= 70


def test_the_session_count_and_task_count_of_each_trial() -> None:
    trials = course_trials(["a", "b", "a", "a", "c"], [1, 1, 1, 1, 1])
    assert [t.task_trial for t in trials] == [1, 1, 2, 3, 1]
    assert [t.session_trial for t in trials] == [1, 2, 3, 4, 5]
    with pytest.raises(ValueError, match="cannot fit"):
        fit_course(trials)


# ---------------------------------------------------------------- named variants


def test_the_varied_variant_is_the_paper_protocols_participant() -> None:
    spec = load_protocol(PAPER).participants.simulated
    assert spec is not None
    assert {k: getattr(spec, k) for k in (*SPREADS, *COURSE)} == VARIANTS["varied"]
    assert not varies(SimulatedConfig(**VARIANTS["fixed"]))
    assert VARIANTS["doubled"]["via_sd"] == 2 * VARIANTS["varied"]["via_sd"]


def test_a_sweep_over_variants_sets_each_points_participants() -> None:
    points = expand_grid(["variation=fixed,practice", "sigma=0.2"])
    plan = new_plan("sweep", load_protocol(PAPER), ns=[3], studies=1, seed=0, points=points)
    assert plan.labels()[1] == {"variation": "practice", "participants.simulated.sigma": "0.2"}
    fixed, practice = (plan.protocol_of(i).participants.simulated for i in range(2))
    assert fixed is not None and practice is not None
    assert fixed.speed_cv == 0.0 and fixed.hesitation == 0.0 and fixed.sigma == 0.2
    assert practice.practice_gain == 0.3 and practice.speed_cv == 0.1 and practice.count == 3


def test_an_unknown_variant_is_refused_by_name() -> None:
    with pytest.raises(UsageError, match="no participant variant.*known: fixed"):
        expand_grid(["variation=fixed,tired"])


# ---------------------------------------------------------------- from a participant's streams


def _streams(scene: Scene, config: SimulatedConfig, n: int) -> list:
    from study.calibrate.streams import TrialStream

    person, out = SimulatedParticipant(config), []
    for k in range(n):
        task = ("notepad", "tape")[k % 2]
        r = run_trial(
            scene, get_task(task), person, NoAssist(), SafetyFilter(),
            rng=np.random.default_rng(100 + k),
        )  # fmt: skip
        steps = r.steps
        out.append(
            TrialStream(
                f"t{k}",
                task,
                "noassist",
                r.success,
                False,
                r.dt,
                steps["ee"],
                np.zeros_like(steps["ee"]),
                steps["grasped"],
                steps["progress"],
                np.repeat(r.target[None, :], len(steps["u_h"]), axis=0),
                steps["u_h"],
            )  # fmt: skip
        )
    return out


def test_a_participants_streams_give_the_path_spread_and_a_course_unless_at_the_stop(
    scene: Scene,
) -> None:
    from study.calibrate.spread import trial_values
    from study.calibrate.spread_streams import path_and_course

    for speed, at_stop in [(0.55, False), (1.0, True)]:
        config = SimulatedConfig(
            style="arc", speed=speed, speed_cv=0.05, via_sd=0.02, lateral_sd=0.02, delay_cv=0.1
        )
        streams = _streams(scene, config, 8)
        read = {s.trial_id: trial_values(s.u, s.dt, s.task, config.patience) for s in streams}
        fits = path_and_course(streams, read, config, lag=10)
        assert {"via_sd", "lateral_sd", "practice_gain", "fatigue_rate"} <= set(fits)
        assert 0.005 < fits["via_sd"].value < 0.05 and 0.005 < fits["lateral_sd"].value < 0.05
        assert fits["practice_gain"].identifiable is False or not at_stop
        if at_stop:
            assert "stop" in fits["fatigue_rate"].note
