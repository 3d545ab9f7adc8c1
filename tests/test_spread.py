"""The spread of a participant's trials from its recordings: per-trial values, SDs, intervals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from assist.base import NoAssist
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.calibrate.spread import TrialValues, fit_spread, patience_steps, trial_values
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.trial.loop import run_trial
from study.trial.tasks import get_task

DT = 0.02


def _commands(first: int, pushes: list[int], gap: int, level: float) -> np.ndarray:
    """Idle for ``first`` steps, then pushes of the given lengths, ``gap`` idle steps apart."""
    rows = [np.zeros((first, 3))]
    for k, n in enumerate(pushes):
        if k:
            rows.append(np.zeros((gap, 3)))
        rows.append(np.tile([level, 0.0, 0.0], (n, 1)))
    return np.vstack(rows)


def test_values_of_hand_made_commands() -> None:
    m = patience_steps(0.1)
    u = _commands(first=17, pushes=[30, 60, 40], gap=10 + m, level=0.6)
    v = trial_values(u, DT, "tape", 0.1)
    assert v.start == pytest.approx(16.5 * DT)  # the first input at step 17: start in (16, 17] dt
    assert v.delay == pytest.approx(10.5 * DT)  # probes of floor(delay / dt) + m idle steps
    assert v.level == pytest.approx(0.6) and v.level_se == pytest.approx(0.0, abs=1e-12)


def test_values_of_a_simulated_trial_are_its_draw(scene: Scene) -> None:
    cfg = SimulatedConfig(
        style="arc", speed=0.6, speed_cv=0.1, delay_cv=0.2, hesitation=0.4, via_sd=0.02
    )
    person = SimulatedParticipant(cfg)
    result = run_trial(
        scene, get_task("tape"), person, NoAssist(), SafetyFilter(), rng=np.random.default_rng(4)
    )
    v = trial_values(result.steps["u_h"], result.dt, "tape", cfg.patience)
    draw = person.draw
    assert abs(v.delay - draw.delay) <= DT / 2 + 1e-9
    assert abs(v.start - (draw.delay + draw.hesitation)) <= DT / 2 + 1e-9
    assert v.level == pytest.approx(draw.speed, rel=0.03)


def test_the_spread_is_the_pooled_sd_within_tasks_with_the_chi_square_interval() -> None:
    logs = {"a": [0.0, 0.1, -0.1], "b": [-0.5, -0.3]}
    values = [TrialValues(t, float("nan"), 1.0, math.exp(x)) for t, xs in logs.items() for x in xs]
    est = fit_spread(values, DT)["speed_cv"]
    ss, df = 0.02 + 0.02, 3  # squares about each task's mean, n - tasks
    assert est.value == pytest.approx(math.sqrt(ss / df))
    low, high = np.sqrt(ss / stats.chi2.ppf([0.975, 0.025], df))
    assert (est.low, est.high) == pytest.approx((low, high))
    assert est.identifiable and "delay_cv" not in fit_spread(values, DT)


def test_a_participant_at_the_stop_has_no_identifiable_speed_spread() -> None:
    values = [TrialValues("a", 0.2, 0.3, x) for x in (0.99, 1.0, 0.97)]
    assert not fit_spread(values, DT)["speed_cv"].identifiable


@settings(max_examples=30, deadline=None)
@given(sd=st.floats(0.01, 0.4), seed=st.integers(0, 2**31))
def test_intervals_cover_at_the_nominal_rate(sd: float, seed: int) -> None:
    # 300 participants of 10 trials whose log levels are exactly normal: the interval
    # must hold the SD in 95 % of them (exact binomial 99.9 % band: 266 to 297)
    rng = np.random.default_rng(seed)
    covered = 0
    for _ in range(300):
        values = [TrialValues("a", 0.2, 0.4, math.exp(sd * z)) for z in rng.standard_normal(10)]
        covered += fit_spread(values, DT, at_stop=False)["speed_cv"].covers(sd)
    low, high = stats.binom.ppf([0.0005, 0.9995], 300, 0.95)
    assert low <= covered <= high


def test_the_hesitation_interval_is_the_exact_exponential_one_widened_by_half_a_step() -> None:
    starts = [0.5, 0.3, 0.9, 0.26]
    values = [TrialValues("a", 0.2, s, 0.5) for s in starts]
    est = fit_spread(values, DT)["hesitation"]
    mean = float(np.mean(starts)) - 0.2
    assert est.value == pytest.approx(mean)
    # 2 n mean / theta is chi-square with 2 n = 8 degrees of freedom
    low, high = 8 * mean / stats.chi2.ppf([0.975, 0.025], 8)
    assert (est.low, est.high) == pytest.approx((low - DT / 2, high + DT / 2))


def test_delays_within_one_step_keep_an_upper_end_of_half_a_step() -> None:
    # every trial reads the same step: no spread is seen, but one up to half a step may hide
    values = [TrialValues("a", 0.21, 0.5, 0.6) for _ in range(6)]
    est = fit_spread(values, DT)["delay_cv"]
    assert est.value == 0.0 and est.low == 0.0
    assert est.high == pytest.approx(DT / (2 * 0.21))
    assert est.covers(0.01)
