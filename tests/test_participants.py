import numpy as np
import pytest

from assist.base import Assistant, NoAssist
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.errors import StudyError
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.people.table import STYLES
from study.trial.loop import TrialResult, run_trial
from study.trial.tasks import TASKS, get_task
from study.trial.teleop import InterfaceConfig, JoystickCommand, Observation


def _trial(
    scene: Scene, task: str, seed: int, assistant: Assistant | None = None, **config: object
) -> TrialResult:
    participant = SimulatedParticipant(SimulatedConfig(**config))  # type: ignore[arg-type]
    return run_trial(
        scene,
        get_task(task),
        participant,
        assistant or NoAssist(),
        SafetyFilter(),
        rng=np.random.default_rng(seed),
    )


def _input_time(result: TrialResult) -> float:
    return float(np.sum(np.linalg.norm(result.steps["u_h"], axis=1) > 0) * result.dt)


@pytest.mark.parametrize("style", STYLES)
@pytest.mark.parametrize("task", list(TASKS))
def test_every_style_completes_every_task_unassisted(scene: Scene, style: str, task: str) -> None:
    # Two seeds here; the full count over 20 seeds is a CLI run (see the issue note).
    for seed in (0, 1):
        result = _trial(scene, task, seed, style=style, sigma=0.1)
        assert result.success, (style, task, seed, result.outcome)
        assert result.faults == 0


def test_arc_rises_over_the_clutter_and_direct_does_not(scene: Scene) -> None:
    direct = _trial(scene, "cup", 0, style="direct")
    arc = _trial(scene, "cup", 0, style="arc")
    start_z = direct.steps["ee"][0, 2]
    assert direct.steps["ee"][:, 2].max() <= start_z + 0.01
    assert arc.steps["ee"][:, 2].max() - direct.steps["ee"][:, 2].max() > 0.05


def test_cautious_is_slower_and_descends_onto_the_target_from_above(scene: Scene) -> None:
    direct = _trial(scene, "notepad", 0, style="direct", sigma=0.0)
    cautious = _trial(scene, "notepad", 0, style="cautious", sigma=0.0)
    assert cautious.duration_s > 1.5 * direct.duration_s
    target = scene.target("notepad")
    ee = cautious.steps["ee"]
    low = ee[:, 2] < target[2] + 0.08  # the last 8 cm of height
    horizontal = np.linalg.norm(ee[low, :2] - target[:2], axis=1)
    assert horizontal.max() < 0.03  # it came down vertically
    ee_d = direct.steps["ee"]
    low_d = ee_d[:, 2] < target[2] + 0.08
    assert np.linalg.norm(ee_d[low_d, :2] - target[:2], axis=1).max() > 0.05  # direct slants in


def test_same_seed_gives_identical_commands_and_different_seeds_differ(scene: Scene) -> None:
    a = _trial(scene, "tape", 5, sigma=0.2)
    b = _trial(scene, "tape", 5, sigma=0.2)
    c = _trial(scene, "tape", 6, sigma=0.2)
    np.testing.assert_array_equal(a.steps["u_h"], b.steps["u_h"])
    np.testing.assert_array_equal(a.steps["q"], b.steps["q"])
    n = min(a.n_steps, c.n_steps)
    assert not np.array_equal(a.steps["u_h"][:n], c.steps["u_h"][:n])


def test_noise_sigma_is_in_units_of_full_deflection() -> None:
    p = SimulatedParticipant(
        SimulatedConfig(sigma=0.3, deadband=0.0, probe_after=1e9, probe_max=1e9)
    )
    p.reset(get_task("tape"), np.random.default_rng(0))
    target = np.array([1.0, 0.0, 0.0])
    obs = Observation(
        1.0, np.zeros(3), np.zeros(3), False, 0.0, target
    )  # far: full deflection along x
    u = np.array([p.command(obs).translation for _ in range(4000)])
    kept = np.all(np.abs(u) < 1.0, axis=1)  # ignore saturated samples
    assert np.std(u[kept, 1]) == pytest.approx(0.3, rel=0.05)
    assert np.std(u[kept, 2]) == pytest.approx(0.3, rel=0.05)


def test_deadband_zeroes_small_deflections() -> None:
    p = SimulatedParticipant(SimulatedConfig(sigma=0.0, deadband=0.2, gain=1.0))
    p.reset(get_task("tape"), np.random.default_rng(0))
    near = Observation(1.0, np.zeros(3), np.zeros(3), False, 0.0, np.array([0.02, 0.0, 0.0]))
    assert not p.command(near).active  # wants 0.02 m/s = 0.13 of full deflection < 0.2
    # after the reaction delay (0.2 s = 10 steps) it sees the far target and pushes
    commands = [
        p.command(
            Observation(
                1.02 + 0.02 * k, np.zeros(3), np.zeros(3), False, 0.0, np.array([0.2, 0.0, 0.0])
            )
        )
        for k in range(11)
    ]
    assert not any(c.active for c in commands[:9])
    assert commands[-1].active


def test_bad_participant_settings_name_the_field() -> None:
    with pytest.raises(StudyError, match="unknown style 'zigzag'"):
        SimulatedConfig(style="zigzag")
    with pytest.raises(StudyError, match="unknown tasks \\['fridge'\\]"):
        SimulatedConfig(styles={"fridge": "arc"})
    with pytest.raises(StudyError, match="out of range: sigma"):
        SimulatedConfig(sigma=-0.1)
    with pytest.raises(StudyError, match="finite"):
        JoystickCommand(np.array([np.nan, 0.0, 0.0]))


class _Helper(Assistant):
    """A scripted assistant that knows the task: moves the hand towards ``goal`` at ``beta``."""

    name = "helper"

    def __init__(self, scene: Scene, goal: np.ndarray, beta: float, speed: float = 0.15) -> None:
        self.scene, self.goal, self.beta, self.speed = scene, goal, beta, speed

    def reset(self) -> None:
        pass

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        panda = self.scene.panda
        err = self.goal - panda.point("ee")
        v = 2.0 * err
        v *= min(1.0, self.speed / max(float(np.linalg.norm(v)), 1e-9))
        return panda.cartesian_to_joint(
            v, posture_gain=1.0, orientation=panda.home_orientation
        ), self.beta


def test_a_participant_lets_a_helpful_robot_work(scene: Scene) -> None:
    alone = _trial(scene, "notepad", 3)
    helped = _trial(scene, "notepad", 3, assistant=_Helper(scene, scene.target("notepad"), 1.0))
    assert helped.success
    assert _input_time(helped) < 0.3 * _input_time(alone)


def test_a_participant_keeps_pushing_against_a_robot_that_goes_elsewhere(scene: Scene) -> None:
    wrong = _Helper(scene, scene.target("glass"), 0.5)
    result = _trial(scene, "tape", 3, assistant=wrong)
    pushing = np.linalg.norm(result.steps["u_h"], axis=1) > 0
    assert pushing.mean() > 0.7
    dots = np.einsum("ij,ij->i", result.steps["a_h"], result.steps["a_r"])
    assert np.mean(dots[pushing] < 0) > 0.3


def test_an_impatient_participant_pushes_along_a_robot_that_crawls(scene: Scene) -> None:
    """The robot heads the right way at 0.05 m/s, a third of the participant's cruise speed.

    With ``agree_speed`` 0.25 that counts as help: a patient participant lets it
    crawl; an impatient one pushes whenever the reach falls behind 1.5 times
    their own time (at beta 0.9 their push adds little, so they push a lot).
    """
    crawl = _Helper(scene, scene.target("cup"), 0.9, speed=0.05)
    patient = _trial(scene, "cup", 3, assistant=crawl, agree_speed=0.25, impatience=0.0)
    impatient = _trial(scene, "cup", 3, assistant=crawl, agree_speed=0.25, impatience=1.5)
    assert patient.success and impatient.success
    assert impatient.duration_s < patient.duration_s - 2.0
    assert _input_time(impatient) > 5.0 * _input_time(patient)
    # on schedule, nobody is impatient: a robot at full speed is left to work
    quick = _Helper(scene, scene.target("cup"), 1.0)
    helped = _trial(scene, "cup", 3, assistant=quick, impatience=1.5)
    assert _input_time(helped) == _input_time(
        _trial(scene, "cup", 3, assistant=quick, impatience=0)
    )


def test_trust_grows_with_assisted_successes_and_lowers_effort(scene: Scene) -> None:
    config = {"trust_rate": 0.5, "agree_speed": 0.9}
    p = SimulatedParticipant(SimulatedConfig(**config))  # type: ignore[arg-type]
    slow_helper = _Helper(scene, scene.target("cup"), 0.6)  # helps, but slower than wanted
    task = get_task("cup")
    first = run_trial(scene, task, p, slow_helper, SafetyFilter(), rng=np.random.default_rng(1))
    for seed in range(2, 5):
        run_trial(scene, task, p, slow_helper, SafetyFilter(), rng=np.random.default_rng(seed))
    assert p.trust > 0.4
    later = run_trial(scene, task, p, slow_helper, SafetyFilter(), rng=np.random.default_rng(1))
    assert _input_time(later) < _input_time(first)
    # unassisted successes build no trust
    q = SimulatedParticipant(SimulatedConfig(**config))  # type: ignore[arg-type]
    run_trial(scene, task, q, NoAssist(), SafetyFilter(), rng=np.random.default_rng(1))
    assert q.trust == 0.0


def test_interface_speed_scales_the_hand_speed(scene: Scene) -> None:
    fast = InterfaceConfig(max_speed=0.2)
    p = SimulatedParticipant(SimulatedConfig(sigma=0.0), interface=fast)
    result = run_trial(
        scene,
        get_task("cup"),
        p,
        NoAssist(),
        SafetyFilter(),
        rng=np.random.default_rng(0),
        interface=fast,
    )
    speed = np.linalg.norm(np.diff(result.steps["ee"], axis=0), axis=1) / result.dt
    assert speed.max() == pytest.approx(0.2, rel=0.1)
