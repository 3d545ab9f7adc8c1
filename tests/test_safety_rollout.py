"""The safety filter in the loop with the physics: limits hold on the measured states."""

from collections.abc import Callable

import numpy as np
import pytest

from robot.panda import HOME_Q, Panda
from robot.safety import FilterStatus, SafetyFilter
from robot.scene import Scene

# Tolerances for quantities measured from the simulated states. PyBullet's
# velocity motors track a filtered command to within TRACKING_TOL per 20 ms
# step: smooth commands within 1e-5 rad, but commands that jump by a full
# acceleration bound every step (these rollouts) lag by up to 4.3e-3 rad
# (p99 3.5e-3 rad over the random rollout), and a finger brushing the table
# shoves a joint by up to 1.1e-2 rad. Measured velocities and accelerations
# are finite differences of positions, so they inherit that error; the
# commands themselves are checked exactly, and the position limits exactly
# (the filter's 0.02 rad margin absorbs the tracking error).
TRACKING_TOL = 5e-3  # [rad]
HEIGHT_TOL = 3e-3  # [m] linearisation of the barrier over one step

Commander = Callable[[Panda, int], np.ndarray]


def _rollout(arm: Scene | Panda, command: Commander, steps: int) -> dict[str, np.ndarray]:
    if isinstance(arm, Scene):
        arm.reset()
        panda = arm.panda
    else:
        panda = arm
        panda.reset(HOME_Q)
    flt = SafetyFilter(panda.limits)
    a_prev = np.zeros(7)
    qs, heights, safe, status = [panda.q], [], [], []
    for k in range(steps):
        state = panda.filter_state(a_prev)
        heights.append(state.heights)
        result = flt(state, command(panda, k))
        panda.apply(result.safe)
        a_prev = result.command
        qs.append(panda.q)
        safe.append(result.command)
        status.append(int(result.status))
    heights.append(panda.filter_state(a_prev).heights)
    return {
        "q": np.array(qs),
        "heights": np.array(heights),
        "safe": np.array(safe),
        "status": np.array(status),
        "faults": np.array(flt.faults),
    }


def _check_limits(panda: Panda, log: dict[str, np.ndarray]) -> None:
    lim = panda.limits
    dt = panda.dt
    q = log["q"]
    assert np.all(q >= lim.q_min) and np.all(q <= lim.q_max), (
        "a joint left Franka's position limits"
    )
    assert log["heights"].min() >= SafetyFilter().config.table_margin - HEIGHT_TOL
    vel = np.diff(q, axis=0) / dt
    assert np.all(np.abs(vel) <= lim.v_max + TRACKING_TOL / dt)
    acc = np.diff(vel, axis=0) / dt
    assert np.all(np.abs(acc) <= lim.a_max + 2 * TRACKING_TOL / dt**2)
    # the commands themselves satisfy the limits exactly
    assert np.all(np.abs(log["safe"]) <= lim.v_max + 1e-9)
    assert np.all(np.abs(np.diff(log["safe"], axis=0)) <= lim.a_max * dt + 1e-9)
    # and the physics executed them
    tracking = np.abs(q[1:] - (q[:-1] + dt * log["safe"]))
    assert tracking.max() < TRACKING_TOL


def test_random_commands_for_ten_seconds_stay_within_every_limit(scene: Scene) -> None:
    rng = np.random.default_rng(11)
    walk = np.zeros(7)

    def command(_: Panda, k: int) -> np.ndarray:
        nonlocal walk
        walk = 0.9 * walk + rng.normal(0.0, 0.4, 7)
        return walk

    log = _rollout(scene, command, 500)
    _check_limits(scene.panda, log)
    assert np.sum(log["status"] == FilterStatus.CLAMPED) > 50  # the limits were exercised
    assert int(log["faults"]) == 0


@pytest.mark.parametrize("joint", range(7))
def test_full_speed_into_a_joint_limit_stops_in_time(panda: Panda, joint: int) -> None:
    # The bare arm: sweeping a joint end to end in the scene would hit the
    # furniture, which the filter does not model (contacts are not its job).
    lim = panda.limits

    def command(_: Panda, k: int) -> np.ndarray:
        a = np.zeros(7)
        a[joint] = (2.0 if k < 100 else -2.0) * lim.v_max[joint]  # twice the limit, both ways
        return a

    log = _rollout(panda, command, 200)
    _check_limits(panda, log)
    q = log["q"][:, joint]
    span = lim.q_max[joint] - lim.q_min[joint]
    # it really went to the limits (or was stopped by the table barrier on the way)
    moved = max(q.max() - HOME_Q[joint], HOME_Q[joint] - q.min())
    assert moved > 0.15 * span
    assert int(log["faults"]) == 0


# Spots clear of the objects: the filter keeps the hand off the table, not off the soup can.
@pytest.mark.parametrize("xy", [(0.35, 0.08), (0.35, 0.35), (0.32, -0.28), (0.68, 0.36)])
def test_end_effector_driven_into_the_table_stops_above_the_margin(
    scene: Scene, xy: tuple[float, float]
) -> None:
    target = np.array([xy[0], xy[1], -0.2])

    def command(p: Panda, k: int) -> np.ndarray:
        err = target - p.point("ee")
        v = 0.5 * err / np.linalg.norm(err)  # 0.5 m/s towards a point under the table
        return p.cartesian_to_joint(v, orientation=p.home_orientation)

    log = _rollout(scene, command, 150)
    _check_limits(scene.panda, log)
    # it got down to the margin and stayed there
    margin = SafetyFilter().config.table_margin
    assert log["heights"][-1, 0] == pytest.approx(margin, abs=0.01)
    assert int(log["faults"]) == 0
