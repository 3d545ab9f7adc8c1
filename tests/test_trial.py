import dataclasses

import numpy as np
import pytest

from analysis.schema import STEP_WIDTHS
from assist.base import Assistant, NoAssist
from robot.safety import FilterStatus, SafetyFilter
from robot.scene import Scene
from study.errors import StudyError
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.trial.loop import run_trial
from study.trial.tasks import Task, get_task
from study.trial.teleop import IDLE, JoystickCommand, Observation, Participant


class _Scripted(Participant):
    """Pushes +x for ``n`` steps, then stops the trial (or idles)."""

    def __init__(self, n: int, stop: bool = True) -> None:
        self.n, self.stop, self.k = n, stop, 0

    def reset(self, task: Task, rng: np.random.Generator) -> None:
        self.k = 0

    def command(self, obs: Observation) -> JoystickCommand:
        self.k += 1
        if self.k > self.n:
            return JoystickCommand(stop=True) if self.stop else IDLE
        return JoystickCommand(np.array([1.0, 0.0, 0.0]))


def test_a_trial_stopped_before_its_first_step_has_measures_and_no_steps(scene: Scene) -> None:
    """Why: a person pressing stop at once crashed the session's summary (empty steps table)."""
    rng = np.random.default_rng(0)
    result = run_trial(
        scene, get_task("notepad"), _Scripted(0), NoAssist(), SafetyFilter(), rng=rng
    )
    assert result.outcome == "aborted" and result.n_steps == 0
    metrics = result.metrics(reference_time_s=10.0)
    assert metrics["input_time_s"] == 0.0 and metrics["duration_s"] == 0.0
    assert metrics["success"] == 0.0 and metrics["faults"] == 0.0
    assert np.isnan(metrics["effort"]) and np.isnan(metrics["mean_beta"])
    assert metrics["final_error_m"] == result.final_error_m > 0
    ran = run_trial(scene, get_task("notepad"), _Scripted(3), NoAssist(), SafetyFilter(), rng=rng)
    assert set(ran.metrics(reference_time_s=10.0)) == set(metrics)  # the same measures


def test_every_step_is_recorded_with_consistent_shapes(scene: Scene) -> None:
    result = run_trial(
        scene,
        get_task("notepad"),
        SimulatedParticipant(),
        NoAssist(),
        SafetyFilter(),
        rng=np.random.default_rng(0),
    )
    n = result.n_steps
    assert result.success and n == round(result.duration_s / result.dt)
    for name, width in STEP_WIDTHS.items():
        assert result.steps[name].shape == ((n,) if width == 1 else (n, width)), name
    np.testing.assert_allclose(np.diff(result.steps["t"]), result.dt)
    # no assistance: the blend is the human's command, and beta is zero throughout
    np.testing.assert_array_equal(result.steps["a"], result.steps["a_h"])
    assert result.mean_beta == 0.0
    # the executed command is the filtered one, and the arm followed it
    q_prev = np.vstack([result.q_start, result.steps["q"][:-1]])
    np.testing.assert_allclose(
        result.steps["q"], q_prev + result.dt * result.steps["a_safe"], atol=5e-3
    )
    # idle steps carry exactly zero human action
    idle = np.linalg.norm(result.steps["u_h"], axis=1) == 0
    assert idle.any() and np.all(result.steps["a_h"][idle] == 0)


def test_step_frame_and_interaction_line_up_with_the_steps(scene: Scene) -> None:
    result = run_trial(
        scene,
        get_task("tape"),
        SimulatedParticipant(),
        NoAssist(),
        SafetyFilter(),
        rng=np.random.default_rng(1),
    )
    frame = result.step_frame()
    assert len(frame) == result.n_steps
    np.testing.assert_array_equal(frame[[f"q_{i}" for i in range(7)]].to_numpy(), result.steps["q"])
    np.testing.assert_array_equal(frame[["ee_x", "ee_y", "ee_z"]].to_numpy(), result.steps["ee"])
    inter = result.interaction()
    # each human command is paired with the state it was issued from
    np.testing.assert_array_equal(inter.q[0], result.q_start)
    np.testing.assert_array_equal(inter.q[1:], result.steps["q"][:-1])
    np.testing.assert_array_equal(inter.a_h, result.steps["a_h"])
    assert inter.task == "tape"


def test_a_stop_from_the_participant_aborts_and_keeps_the_steps(scene: Scene) -> None:
    result = run_trial(
        scene,
        get_task("cup"),
        _Scripted(12),
        NoAssist(),
        SafetyFilter(),
        rng=np.random.default_rng(0),
    )
    assert result.outcome == "aborted" and not result.success
    assert result.n_steps == 12


def test_a_trial_times_out(scene: Scene) -> None:
    short = dataclasses.replace(get_task("cup"), timeout=0.5)
    result = run_trial(
        scene,
        short,
        _Scripted(5, stop=False),
        NoAssist(),
        SafetyFilter(),
        rng=np.random.default_rng(0),
    )
    assert result.outcome == "timeout"
    assert result.duration_s == pytest.approx(0.5, abs=0.021)


class _Broken(Assistant):
    name = "broken"

    def reset(self) -> None:
        pass

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        return np.full(7, np.nan), 1.0


def test_a_non_finite_assistant_is_a_fault_of_each_step_and_the_human_still_drives(
    scene: Scene,
) -> None:
    short = dataclasses.replace(get_task("cup"), timeout=1.0)
    result = run_trial(
        scene,
        short,
        _Scripted(100, stop=False),
        _Broken(),
        SafetyFilter(),
        rng=np.random.default_rng(0),
    )
    assert result.faults == result.n_steps  # every proposal was NaN
    assert np.all(result.steps["filter_status"] == int(FilterStatus.FAULT))
    assert np.all(np.isfinite(result.steps["a_safe"]))
    np.testing.assert_array_equal(result.steps["a"], result.steps["a_h"])  # the human alone
    moved = result.steps["ee"][-1] - result.steps["ee"][0]
    assert moved[0] > 0.05  # the scripted +x push still moves the hand


class _WrongShape(_Broken):
    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        return np.zeros(6), 0.5


def test_an_assistant_with_the_wrong_action_shape_is_a_clear_error(scene: Scene) -> None:
    with pytest.raises(StudyError, match=r"a_R of shape \(6,\)"):
        run_trial(
            scene,
            get_task("cup"),
            _Scripted(3),
            _WrongShape(),
            SafetyFilter(),
            rng=np.random.default_rng(0),
        )


def test_simulated_skills_open_the_drawer_and_lift_the_glass(scene: Scene) -> None:
    config = SimulatedConfig(sigma=0.1)
    drawer = run_trial(
        scene,
        get_task("drawer"),
        SimulatedParticipant(config),
        NoAssist(),
        SafetyFilter(),
        rng=np.random.default_rng(0),
    )
    assert drawer.success and scene.part("drawer").achieved() >= 0.15
    assert drawer.steps["grasped"][-1] and not drawer.steps["grasped"][0]
    glass = run_trial(
        scene,
        get_task("glass"),
        SimulatedParticipant(config),
        NoAssist(),
        SafetyFilter(),
        rng=np.random.default_rng(0),
    )
    assert glass.success and scene.part("glass").achieved() >= 0.10


class _OneBuffer(Assistant):
    """Returns the same array every step, rewritten in place with the step's number."""

    name = "one_buffer"

    def __init__(self) -> None:
        self.buffer, self.k, self.seen = np.zeros(7), 0, []

    def reset(self) -> None:
        self.k = 0

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        self.seen.append(a_h)
        self.buffer[:] = 1e-3 * self.k
        self.k += 1
        return self.buffer, 0.0


def test_each_step_records_the_values_it_had_when_an_assistant_reuses_its_array(
    scene: Scene,
) -> None:
    assistant = _OneBuffer()
    result = run_trial(
        scene,
        get_task("cup"),
        _Scripted(12),
        assistant,
        SafetyFilter(),
        rng=np.random.default_rng(0),
    )
    steps = result.steps
    assert np.array_equal(steps["a_r"][:, 3], 1e-3 * np.arange(result.n_steps))
    # the human's command the assistant saw is the one recorded, and it cannot be changed
    assert all(np.array_equal(a, row) for a, row in zip(assistant.seen, steps["a_h"], strict=True))
    with pytest.raises(ValueError):
        assistant.seen[0][0] = 1.0
    assert all(not arr.flags.writeable for arr in steps.values())
