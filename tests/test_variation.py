"""Trial-to-trial variation, practice and fatigue of the simulated participant."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import numerics

from assist.base import NoAssist
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.errors import StudyError
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.people.table import STYLES
from study.people.variation import draw_trial, time_factor
from study.trial.loop import TrialResult, run_trial
from study.trial.tasks import get_task
from study.trial.teleop import Participant

GOLDEN = Path(__file__).parent / "data" / "participant_golden.npz"
VARIED: dict[str, Any] = {
    "speed_cv": 0.1,
    "delay_cv": 0.15,
    "via_sd": 0.02,
    "lateral_sd": 0.02,
    "hesitation": 0.3,
}


def _run(scene: Scene, person: Participant, task: str, seed: int) -> TrialResult:
    return run_trial(
        scene, get_task(task), person, NoAssist(), SafetyFilter(), rng=np.random.default_rng(seed)
    )


def test_time_factor_is_the_power_law_of_practice_times_linear_fatigue() -> None:
    cfg = SimulatedConfig(practice_gain=0.3, practice_rate=0.5, fatigue_onset=10, fatigue_rate=0.02)
    # by hand: (1 + 0.3 / sqrt(4)) * (1 + 0.02 * (15 - 10)) = 1.15 * 1.1
    assert time_factor(cfg, 4, 15) == pytest.approx(1.265, abs=1e-12)
    assert time_factor(cfg, 1, 3) == pytest.approx(1.3, abs=1e-12)  # no fatigue before the onset
    assert time_factor(SimulatedConfig(), 1, 50) == 1.0


def test_a_draw_is_the_formula_on_a_child_of_the_trial_seed_and_leaves_the_trial_stream() -> None:
    cfg = SimulatedConfig(speed=0.8, delay=0.2, arc_rise=0.12, practice_gain=0.3, **VARIED)
    rng = np.random.default_rng(7)
    draw = draw_trial(cfg, "arc", rng, 4, 2)
    # a second computation: the first child of SeedSequence(7)
    child = np.random.default_rng(np.random.SeedSequence(7, spawn_key=(0,)))
    z, wait = child.standard_normal(4), child.standard_exponential()
    assert draw.speed == pytest.approx(0.8 * math.exp(0.1 * z[0]) / 1.15, rel=1e-12)
    assert draw.delay == pytest.approx(0.2 * math.exp(0.15 * z[1]), rel=1e-12)
    assert draw.via_height == pytest.approx(max(0.0, 0.12 + 0.02 * z[2]), rel=1e-12)
    assert draw.lateral == pytest.approx(0.02 * z[3], rel=1e-12)
    assert draw.hesitation == pytest.approx(0.3 * wait, rel=1e-12)
    assert draw.time_factor == pytest.approx(1.15, rel=1e-12)
    # the trial's own stream (joystick noise) is where it was
    assert rng.standard_normal() == np.random.default_rng(7).standard_normal()


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    speed=st.floats(0.05, 1.0),
    cv=st.floats(0.0, 0.5),
    k=st.integers(1, 40),
    n=st.integers(1, 80),
    style=st.sampled_from(STYLES),
)
def test_draws_stay_in_range_and_practice_only_ever_speeds_up(
    seed: int, speed: float, cv: float, k: int, n: int, style: str
) -> None:
    cfg = SimulatedConfig(
        speed=speed, speed_cv=cv, delay_cv=cv, via_sd=0.05, hesitation=1.0,
        practice_gain=0.5, fatigue_onset=20, fatigue_rate=0.01,
    )  # fmt: skip
    draw = draw_trial(cfg, style, np.random.default_rng(seed), k, n)
    assert 0 < draw.speed <= 1 and draw.delay > 0
    assert draw.via_height >= 0 and draw.hesitation >= 0
    assert time_factor(cfg, k + 1, n) < time_factor(cfg, k, n)
    assert time_factor(cfg, k, n + 1) >= time_factor(cfg, k, n)


def test_the_spread_of_the_draws_is_the_configured_one() -> None:
    cfg = SimulatedConfig(speed=0.5, speed_cv=0.1, delay_cv=0.2, hesitation=0.4)
    draws = [draw_trial(cfg, "direct", np.random.default_rng(s), 1, 1) for s in range(2000)]
    log_speed = np.log([d.speed for d in draws])
    log_delay = np.log([d.delay for d in draws])
    # 2000 draws: the SD's standard error is about SD / sqrt(2 * 2000) = 1.6 % of it
    assert np.std(log_speed, ddof=1) == pytest.approx(0.1, rel=0.06)
    assert np.std(log_delay, ddof=1) == pytest.approx(0.2, rel=0.06)
    assert np.mean([d.hesitation for d in draws]) == pytest.approx(0.4, rel=0.08)


def test_off_the_participant_is_todays_bit_for_bit(scene: Scene) -> None:
    # the participant from before the spreads existed, recorded once as golden arrays
    # (tests/data/participant_golden.npz: its commands and the arm's states in these real
    # trials of every style) against today's with every spread, gain and rate at 0, over a
    # sequence of trials (counts advance). The trials run PyBullet, so the arrays are
    # compared to a tolerance (1e-9) far below a control step's motion, not bit for bit.
    numerics.require_pinned()
    golden = np.load(GOLDEN)
    for style in STYLES:
        new = SimulatedParticipant(SimulatedConfig(style=style, sigma=0.1))
        for seed, task in enumerate(("notepad", "drawer")):
            b = _run(scene, new, task, seed)
            for name in ("u_h", "q", "ee", "beta"):
                want = golden[f"{style}/{task}/{name}"]
                assert b.steps[name].shape == want.shape, (style, task, name)
                np.testing.assert_allclose(b.steps[name], want, rtol=0, atol=1e-9, err_msg=style)
        assert new.trials_of == {"notepad": 1, "drawer": 1} and new.trials_done == 2


def test_practice_counts_trials_per_task_and_fatigue_per_session() -> None:
    cfg = SimulatedConfig(practice_gain=0.4, practice_rate=1.0, fatigue_onset=2, fatigue_rate=0.1)
    person = SimulatedParticipant(cfg)
    factors = []
    for task in ("notepad", "tape", "notepad", "notepad"):
        person.reset(get_task(task), np.random.default_rng(0))
        factors.append(person.draw.time_factor)
        person.end_trial(True, assisted=False)
    person.end_trial(True, assisted=False, task="tape")  # a replayed trial names its task
    person.reset(get_task("tape"), np.random.default_rng(0))
    factors.append(person.draw.time_factor)
    # by hand: (1 + 0.4 / k) * (1 + 0.1 * max(0, n - 2)) for (k, n) = (1,1) (1,2) (2,3) (3,4) (3,6)
    expected = [1.4, 1.4, 1.2 * 1.1, (1 + 0.4 / 3) * 1.2, (1 + 0.4 / 3) * 1.4]
    assert factors == pytest.approx(expected, rel=1e-12)


def test_practice_makes_the_first_trial_slower_by_the_factor(scene: Scene) -> None:
    cfg = SimulatedConfig(style="direct", sigma=0.0, speed=0.8, practice_gain=0.5)
    person = SimulatedParticipant(cfg)
    first = _run(scene, person, "tape", 0)
    practised = _run(
        scene,
        SimulatedParticipant(SimulatedConfig(style="direct", sigma=0.0, speed=0.8)),
        "tape",
        0,
    )
    # cruise at 0.8 / 1.5: the cruise part of the trial takes 1.5 times as long
    assert first.duration_s > 1.3 * practised.duration_s
    second = _run(scene, person, "tape", 0)
    assert practised.duration_s < second.duration_s < first.duration_s


def test_hesitation_and_delay_of_the_draw_hold_back_the_first_input(scene: Scene) -> None:
    person = SimulatedParticipant(SimulatedConfig(sigma=0.0, delay_cv=0.3, hesitation=0.5))
    result = _run(scene, person, "tape", 3)
    start = person.draw.delay + person.draw.hesitation
    first = int(np.argmax(np.linalg.norm(result.steps["u_h"], axis=1) > 0))
    assert result.steps["t"][first] - result.dt == pytest.approx(
        math.ceil(start / result.dt - 1e-9) * result.dt, abs=1e-9
    )


def test_a_sideways_offset_bends_the_direct_path(scene: Scene) -> None:
    straight = _run(scene, SimulatedParticipant(SimulatedConfig(sigma=0.0)), "tape", 0)
    cfg = SimulatedConfig(sigma=0.0, lateral_sd=0.05)
    # a seed whose draw bends the path by more than 4 cm (decided from the draw alone)
    seed = next(
        s
        for s in range(50)
        if abs(draw_trial(cfg, "direct", np.random.default_rng(s), 1, 1).lateral) > 0.04
    )
    person = SimulatedParticipant(cfg)
    bent = _run(scene, person, "tape", seed)

    def off_line(result: TrialResult) -> float:
        ee = result.steps["ee"][:, :2]
        line = ee[-1] - ee[0]
        normal = np.array([-line[1], line[0]]) / np.linalg.norm(line)
        return float(np.max(np.abs((ee - ee[0]) @ normal)))

    assert off_line(straight) < 0.01
    # it heads for the offset via point; the gain's approach cuts the corner a little
    assert off_line(bent) > 0.5 * abs(person.draw.lateral) > 0.005
    assert bent.success


def test_negative_settings_are_refused_by_name() -> None:
    with pytest.raises(StudyError, match="out of range: speed_cv, hesitation"):
        SimulatedConfig(speed_cv=-0.1, hesitation=-1.0)
