import numpy as np
import pytest

from robot.command import SafeCommand
from robot.errors import RobotError, ShapeError
from robot.limits import JointLimits
from robot.panda import HOME_Q, Panda
from robot.safety import FilterConfig, SafetyFilter

# Configurations away from singularities, inside Franka's limits.
CONFIGS = [
    HOME_Q,
    HOME_Q + np.array([0.3, 0.2, -0.2, 0.4, 0.1, -0.3, 0.2]),
    HOME_Q + np.array([-0.5, 0.4, 0.3, 0.6, -0.4, 0.5, -0.6]),
    np.array([0.8, 0.1, -0.4, -1.9, 0.3, 2.2, 1.2]),
]


@pytest.mark.parametrize("name", ["ee", "wrist"])
@pytest.mark.parametrize("q", CONFIGS, ids=range(len(CONFIGS)))
def test_jacobian_matches_central_finite_differences(
    panda: Panda, q: np.ndarray, name: str
) -> None:
    panda.reset(q)
    jac = panda.jacobian(name)[:3]
    h = 1e-6
    fd = np.empty((3, 7))
    for i in range(7):
        e = np.zeros(7)
        e[i] = h
        fd[:, i] = (
            panda.forward_kinematics(q + e, name) - panda.forward_kinematics(q - e, name)
        ) / (2 * h)
    np.testing.assert_allclose(jac, fd, atol=1e-7)


def test_forward_kinematics_leaves_the_state_unchanged(panda: Panda) -> None:
    panda.reset(CONFIGS[1])
    before = panda.point("ee")
    panda.forward_kinematics(CONFIGS[2])
    np.testing.assert_array_equal(panda.point("ee"), before)
    np.testing.assert_array_equal(panda.q, CONFIGS[1])


@pytest.mark.parametrize("q", CONFIGS, ids=range(len(CONFIGS)))
def test_dls_moves_the_end_effector_in_the_commanded_direction(panda: Panda, q: np.ndarray) -> None:
    rng = np.random.default_rng(7)
    for _ in range(6):
        panda.reset(q)
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        a = panda.cartesian_to_joint(0.1 * direction)
        # Away from singularities the map is the exact pseudo-inverse ...
        np.testing.assert_allclose(
            panda.jacobian("ee") @ a, np.r_[0.1 * direction, np.zeros(3)], atol=1e-9
        )
        # ... and executed through the physics for 0.2 s the hand moves that way.
        start = panda.point("ee")
        for _ in range(10):
            panda.apply(SafeCommand.unfiltered(panda, panda.cartesian_to_joint(0.1 * direction)))
        moved = panda.point("ee") - start
        assert moved @ direction / np.linalg.norm(moved) >= 0.99
        # the first step lags (the motors start from rest), so the mean speed is within 10 %
        assert np.linalg.norm(moved) / (10 * panda.dt) == pytest.approx(0.1, rel=0.1)


def test_dls_stays_bounded_at_a_singularity(panda: Panda) -> None:
    stretched = np.array([0.0, 0.0, 0.0, -0.0698, 0.0, 1.0, 0.0])  # elbow nearly straight
    panda.reset(stretched)
    assert np.linalg.svd(panda.jacobian("ee"), compute_uv=False)[-1] < 0.05
    a = panda.cartesian_to_joint(np.array([0.1, 0.0, 0.0]))
    assert np.all(np.isfinite(a))
    assert np.max(np.abs(a)) < 5.0


def test_orientation_hold_corrects_a_tilted_hand(panda: Panda) -> None:
    panda.reset(HOME_Q + np.array([0, 0, 0, 0, 0.3, -0.2, 0.4]))
    err0 = np.linalg.norm(panda.orientation_error(panda.home_orientation))
    for _ in range(50):
        a = panda.cartesian_to_joint(np.zeros(3), orientation=panda.home_orientation)
        panda.apply(SafeCommand.unfiltered(panda, a))
    assert err0 > 0.3
    # proportional correction at gain 2/s: the error decays like exp(-2 t), 0.135 after 1 s
    assert np.linalg.norm(panda.orientation_error(panda.home_orientation)) < 0.2 * err0


TRACKING_TOL = 2e-4  # [rad] per 20 ms step; measured max 4e-5 on smooth commands


def test_apply_advances_q_by_dt_times_the_command(panda: Panda) -> None:
    # q oscillates around home (well inside the limits) at up to 0.6 rad/s and 1.2 rad/s^2.
    panda.reset(HOME_Q)
    phase = np.linspace(0.0, 2.0, 7)
    worst = 0.0
    for k in range(300):
        a = 0.3 * 2.0 * np.cos(2.0 * k * panda.dt + phase)
        q0 = panda.q
        panda.apply(SafeCommand.unfiltered(panda, a))
        worst = max(worst, float(np.max(np.abs(panda.q - (q0 + panda.dt * a)))))
    assert worst < TRACKING_TOL


def test_apply_refuses_raw_arrays_and_commands_filtered_for_another_arm(panda: Panda) -> None:
    with pytest.raises(RobotError, match=r"expected the SafeCommand .* got ndarray"):
        panda.apply(np.zeros(7))  # type: ignore[arg-type]
    with pytest.raises(ShapeError, match=r"velocity: expected shape \(7,\)"):
        SafeCommand.unfiltered(panda, np.zeros(6))
    with pytest.raises(RobotError, match="non-finite"):
        SafeCommand.unfiltered(panda, np.array([0, 0, np.nan, 0, 0, 0, 0]))
    with pytest.raises(RobotError, match="joint 4 .* exceeds v_max"):
        SafeCommand.unfiltered(panda, np.array([0, 0, 0, 0, 2.7, 0, 0]))
    with pytest.raises(RobotError, match="control period"):
        panda.apply(SafeCommand.unfiltered(panda, np.zeros(7)), dt=0.01)
    other_dt = SafetyFilter(config=FilterConfig(dt=0.01, barrier_gain=0.03))
    result = other_dt(panda.filter_state(), np.zeros(7))
    with pytest.raises(RobotError, match="filtered for dt=0.01"):
        panda.apply(result.safe)
    slow = SafetyFilter(JointLimits.franka(velocity_scale=0.5))
    with pytest.raises(RobotError, match="other joint limits"):
        panda.apply(slow(panda.filter_state(), np.zeros(7)).safe)
    with pytest.raises(RobotError, match="other joint limits"):
        slow.check_arm(panda)
    own = SafetyFilter(panda.limits, FilterConfig(dt=panda.dt))
    own.check_arm(panda)
    panda.apply(own(panda.filter_state(), np.full(7, 0.1)).safe)  # the wiring that works


def test_unknown_point_lists_the_known_ones(panda: Panda) -> None:
    with pytest.raises(RobotError, match="known: ee, wrist"):
        panda.jacobian("elbow")


def test_gripper_closes_and_opens(panda: Panda) -> None:
    panda.reset(HOME_Q)
    panda.set_gripper(0.0)
    for _ in range(25):
        panda.apply(SafeCommand.unfiltered(panda, np.zeros(7)))
    assert panda.gripper_opening < 0.005
    panda.set_gripper(0.08)
    for _ in range(25):
        panda.apply(SafeCommand.unfiltered(panda, np.zeros(7)))
    assert panda.gripper_opening > 0.075


def test_a_closed_client_refuses_work() -> None:
    p = Panda()
    p.close()
    p.close()  # idempotent
    with pytest.raises(RobotError, match="closed"):
        p.apply(SafeCommand.unfiltered(p, np.zeros(7)))


def test_gui_helpers_read_a_direct_client_and_fail_cleanly_once_it_is_gone():
    from robot import gui
    from robot.errors import SimulationError

    client = gui.connect(gui=False)
    assert gui.is_connected(client) and gui.connection_method(client) != gui.GUI_METHOD
    assert gui.keyboard_events(client) == {}  # DIRECT clients have no keyboard
    text = gui.DebugText(client, (0.0, 0.0, 1.0), size=1.2)
    text.clear()  # nothing shown yet: a no-op
    gui.disconnect(client)
    gui.disconnect(client)  # idempotent
    assert not gui.is_connected(client)
    with pytest.raises(SimulationError):
        gui.keyboard_events(client)


def test_pacer_waits_until_the_step_is_due(monkeypatch: pytest.MonkeyPatch) -> None:
    import robot.gui
    from robot.gui import Pacer

    clock = [100.0]
    slept: list[float] = []

    def sleep(seconds: float) -> None:
        slept.append(seconds)
        clock[0] += seconds

    monkeypatch.setattr(robot.gui.time, "perf_counter", lambda: clock[0])
    monkeypatch.setattr(robot.gui.time, "sleep", sleep)
    pacer = Pacer(0.01)
    clock[0] += 0.005
    pacer.wait(3)  # due at start + 0.03: sleeps the 0.025 s left
    assert slept == [pytest.approx(0.025)]
    assert clock[0] == pytest.approx(100.03)
    clock[0] += 0.5
    pacer.wait(4)  # long past due: no sleep at all
    assert len(slept) == 1
    assert pacer.achieved_hz(4) == pytest.approx(4 / 0.53)
