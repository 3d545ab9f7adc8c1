"""The filter's fail-safe, recovery, determinism and strict input (issue 14)."""

from __future__ import annotations

import numpy as np
import pytest
import qpsolvers
from hypothesis import given, settings
from hypothesis import strategies as st

from robot.errors import RobotError, ShapeError
from robot.limits import LIBFRANKA_EPS, N_JOINTS, JointLimits
from robot.safety import FilterConfig, FilterState, FilterStatus, SafetyFilter, violation

LIMITS = JointLimits.franka()
CONFIG = FilterConfig()
TOL = 1e-9
DT = CONFIG.dt
A_DT = LIMITS.a_max * DT
Q_HI = LIMITS.q_max - CONFIG.position_margin
Q_LO = LIMITS.q_min + CONFIG.position_margin
MID = 0.5 * (LIMITS.q_min + LIMITS.q_max)


ZEROS = np.zeros(N_JOINTS)


def state_at(q=MID, a_prev=ZEROS, heights=(1.0, 1.0), jac_z=None) -> FilterState:
    jac = np.full((2, N_JOINTS), 0.1) if jac_z is None else np.asarray(jac_z, dtype=float)
    prev = None if a_prev is None else np.asarray(a_prev, dtype=float)
    return FilterState(np.asarray(q, dtype=float).copy(), prev, np.asarray(heights, float), jac)


def hard_rows_hold(a: np.ndarray, a_prev: np.ndarray) -> bool:
    """Velocity and acceleration: the rows no state can make unreachable."""
    prev = np.clip(a_prev, -LIMITS.v_max, LIMITS.v_max)
    return bool(
        np.all(np.isfinite(a))
        and np.all(np.abs(a) <= LIMITS.v_max + TOL)
        and np.all(np.abs(a - prev) <= A_DT + TOL)
    )


# --- strict input --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (np.zeros(7, dtype=bool), "got dtype bool"),
        ([True] * 7, "got dtype bool"),
        (np.zeros(7, dtype=complex), "got dtype complex128"),
        (["0"] * 7, "got dtype <U1"),
        (np.array([0.0] * 6 + [None], dtype=object), "got dtype object"),
        (np.ma.masked_array(np.zeros(7), mask=[True] + [False] * 6), "masked arrays"),
        ([[0.0, 1.0], [0.0]], "ragged or malformed list"),
        (np.zeros(8), r"expected shape \(7,\), got \(8,\)"),
        (0.0, r"expected shape \(7,\), got \(\)"),
    ],
)
def test_malformed_commands_raise_a_shape_error_naming_the_argument(value, expected):
    flt = SafetyFilter(LIMITS, CONFIG)
    with pytest.raises(ShapeError, match=f"command: .*{expected}"):
        flt(state_at(), value)
    assert issubclass(ShapeError, RobotError) and flt.faults == 0


@pytest.mark.parametrize("field", ["q", "a_prev", "heights"])
def test_malformed_state_fields_are_named(field):
    bad = {"q": np.zeros(7, dtype=complex), "a_prev": [1] * 6 + ["x"], "heights": [True, True]}
    fields = {"q": MID, "a_prev": np.zeros(7), "heights": np.ones(2), "jac_z": np.zeros((2, 7))}
    state = FilterState(**{**fields, field: bad[field]})
    with pytest.raises(ShapeError, match=f"FilterState.{field}: "):
        SafetyFilter(LIMITS, CONFIG)(state, np.zeros(7))


def test_integer_arrays_are_real_numbers_and_accepted():
    result = SafetyFilter(LIMITS, CONFIG)(state_at(), np.zeros(7, dtype=int))
    assert result.status is FilterStatus.PASS and result.command.dtype == np.float64


# --- determinism ---------------------------------------------------------------------------------


def test_same_state_and_command_give_the_same_answer_whatever_came_before():
    rng = np.random.default_rng(3)
    probes = []
    for _ in range(40):  # states where the solver runs (table rows binding) and wild commands
        jac = rng.uniform(-0.6, 0.6, (2, N_JOINTS))
        heights = CONFIG.table_margin + rng.uniform(0.0, 0.02, 2)
        a_prev = rng.uniform(-0.5, 0.5, N_JOINTS)
        cmd = -rng.uniform(1.0, 1e6) * jac[rng.integers(2)]
        probes.append((state_at(rng.uniform(Q_LO, Q_HI), a_prev, heights, jac), cmd))
    reference = [SafetyFilter(LIMITS, CONFIG)(s, c) for s, c in probes]
    flt = SafetyFilter(LIMITS, CONFIG)
    for k in rng.permutation(len(probes) * 3) % len(probes):  # a long, shuffled history
        state, cmd = probes[k]
        result = flt(state, cmd)
        assert result.status is reference[k].status
        np.testing.assert_array_equal(result.command, reference[k].command)


def test_the_filter_owns_its_previous_output():
    flt = SafetyFilter(LIMITS, CONFIG)
    first = flt(state_at(), np.full(N_JOINTS, 5.0))  # clamped by the acceleration rows
    np.testing.assert_array_equal(flt.previous, first.command)
    owned = flt(state_at(a_prev=None), np.full(N_JOINTS, 5.0))
    replayed = SafetyFilter(LIMITS, CONFIG)(state_at(a_prev=first.command), np.full(7, 5.0))
    np.testing.assert_array_equal(owned.command, replayed.command)
    assert np.all(owned.command > first.command)  # accelerating from its own output
    flt.reset()
    np.testing.assert_array_equal(flt.previous, np.zeros(N_JOINTS))


# --- the fail-safe -------------------------------------------------------------------------------


def test_the_fail_safe_keeps_the_table_rows_where_joint_wise_braking_broke_them():
    # Two joints whose vertical contributions cancel: the point moves along the table. Braking
    # each joint by its own a_max dt (the old fail-safe) stops joint 2 first and joint 1 keeps
    # pushing the point down; one common factor keeps the cancellation.
    jac = np.zeros((2, N_JOINTS))
    jac[0, 0], jac[0, 1] = -0.5, 0.5
    a_prev = np.zeros(N_JOINTS)
    a_prev[0], a_prev[1] = -1.0, -1.0  # -0.5 * -1 + 0.5 * -1 = 0 m/s vertically
    state = state_at(a_prev=a_prev, heights=(CONFIG.table_margin + 1e-4, 1.0), jac_z=jac)
    old = np.sign(a_prev) * np.maximum(np.abs(a_prev) - A_DT, 0.0)
    assert violation(LIMITS, CONFIG, state, old) > 1e-3 * DT  # the old answer sank
    flt = SafetyFilter(LIMITS, CONFIG)
    result = flt(state, np.full(N_JOINTS, np.nan))
    assert result.status is FilterStatus.FAULT and "non-finite command" in result.fault
    assert violation(LIMITS, CONFIG, state, result.command) <= TOL


def test_a_previous_command_beyond_the_velocity_limit_never_comes_out():
    flt = SafetyFilter(LIMITS, CONFIG)
    state = state_at(a_prev=np.full(N_JOINTS, 1e300))
    for cmd in (np.full(N_JOINTS, np.nan), np.full(N_JOINTS, 1e300), np.zeros(N_JOINTS)):
        result = flt(state, cmd)
        assert np.all(np.abs(result.command) <= LIMITS.v_max)


filtered_step = st.tuples(
    st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7),  # q as a fraction of the range
    st.lists(st.floats(-1.0, 1.0), min_size=7, max_size=7),  # first command / v_max
    st.lists(st.floats(0.0, 0.3), min_size=2, max_size=2),  # clearance above the margin [m]
    st.lists(st.floats(-0.7, 0.7), min_size=14, max_size=14),  # Jacobian z-rows [m/rad]
    st.lists(st.floats(-20.0, 20.0), min_size=7, max_size=7),  # second command [rad/s]
)


@settings(max_examples=150, deadline=None)
@given(filtered_step)
def test_every_fault_along_a_filtered_trajectory_keeps_every_row(step):
    """One filtered step, then a fault: the fail-safe keeps every row, table rows included."""
    q_frac, first, clearance, jac, second = step
    q = Q_LO + np.array(q_frac) * (Q_HI - Q_LO)
    jac_z = np.array(jac).reshape(2, N_JOINTS)
    heights = CONFIG.table_margin + np.array(clearance)
    flt = SafetyFilter(LIMITS, CONFIG)
    s0 = state_at(q, np.zeros(N_JOINTS), heights, jac_z)
    a0 = flt(s0, np.array(first) * LIMITS.v_max * 3).command
    s1 = state_at(q + DT * a0, a0, heights + DT * jac_z @ a0, jac_z)
    a1 = flt(s1, np.array(second)).command
    assert violation(LIMITS, CONFIG, s1, a1) <= TOL
    s2 = state_at(s1.q + DT * a1, a1, s1.heights + DT * jac_z @ a1, jac_z)
    result = flt(s2, np.full(N_JOINTS, np.inf))
    assert result.status is FilterStatus.FAULT
    assert violation(LIMITS, CONFIG, s2, result.command) <= TOL


# --- recovery ------------------------------------------------------------------------------------


@pytest.mark.parametrize("joint", range(N_JOINTS))
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_joint_beyond_its_margined_limit_is_brought_back_as_fast_as_allowed(joint, side):
    flt = SafetyFilter(LIMITS, CONFIG)
    q = MID.copy()
    q[joint] = (Q_HI if side > 0 else Q_LO)[joint] + side * 0.05  # 8x a_max dt^2 for joint 1
    a = np.zeros(N_JOINTS)
    a[joint] = side * LIMITS.v_max[joint]  # and still moving outwards at full speed
    recovered = False
    for k in range(200):
        result = flt(state_at(q, a), np.zeros(N_JOINTS))
        assert result.status is not FilterStatus.FAULT, k  # never a fault, never a freeze
        assert hard_rows_hold(result.command, a)
        recovered = recovered or f"recovery[{joint}]" in result.active
        outside = (q[joint] - Q_HI[joint]) * side > 0 or (Q_LO[joint] - q[joint]) * side > 0
        q_next = q[joint] + DT * result.command[joint]
        if outside and not Q_LO[joint] <= q_next <= Q_HI[joint]:
            # as fast back as the acceleration (then the velocity) limit allows
            fastest = min(-side * a[joint] + A_DT[joint], LIMITS.v_max[joint])
            assert -side * result.command[joint] == pytest.approx(fastest, abs=1e-12), k
        a = result.command
        q = q + DT * a
    assert recovered and np.all(a == 0.0)
    assert Q_LO[joint] - TOL <= q[joint] <= Q_HI[joint] + TOL


def test_a_hand_below_the_table_margin_rises_as_fast_as_the_box_allows():
    jac = np.zeros((2, N_JOINTS))
    jac[0, 1] = 0.5  # joint 2 lifts the hand at 0.5 m/rad
    flt = SafetyFilter(LIMITS, CONFIG)
    heights = np.array([CONFIG.table_margin - 0.02, 1.0])
    a = np.zeros(N_JOINTS)
    a[1] = -LIMITS.v_max[1]  # and diving at full speed
    risen = False
    for k in range(300):
        state = state_at(MID, a, heights, jac)
        result = flt(state, np.zeros(N_JOINTS))
        assert result.status is not FilterStatus.FAULT, k
        assert hard_rows_hold(result.command, a)
        if "recovery[workspace[ee]]" in result.active:
            assert result.command[1] == pytest.approx(min(a[1] + A_DT[1], LIMITS.v_max[1]))
        a = result.command
        heights = heights + DT * jac @ a
        risen = risen or heights[0] >= CONFIG.table_margin
        if risen:
            assert heights[0] >= CONFIG.table_margin - TOL
    assert risen


def test_recovery_leaves_the_least_violation_a_second_solver_finds():
    rng = np.random.default_rng(11)
    for _ in range(30):
        jac = rng.uniform(-0.6, 0.6, (2, N_JOINTS))
        a_prev = -LIMITS.v_max * np.sign(jac[0])  # full speed down
        state = state_at(rng.uniform(Q_LO, Q_HI), a_prev, (CONFIG.table_margin, 1.0), jac)
        flt = SafetyFilter(LIMITS, CONFIG)
        result = flt(state, rng.normal(0.0, 2.0, N_JOINTS))
        problem = flt.build_problem(state, np.zeros(N_JOINTS))
        # reference: min ||slack||^2 over the box with clarabel, variables (a, s)
        n, m = N_JOINTS, 2
        eps = 1e-8
        ref = qpsolvers.solve_qp(
            np.diag([eps] * n + [1.0] * m),
            np.zeros(n + m),
            np.hstack([problem.G, -np.eye(m)]),
            problem.h,
            lb=np.concatenate([problem.lb, np.zeros(m)]),
            ub=np.concatenate([problem.ub, np.full(m, 1e3)]),
            solver="clarabel",
        )
        best = np.sum(np.maximum(problem.G @ ref[:n] - problem.h, 0.0) ** 2)
        ours = np.sum(np.maximum(problem.G @ result.command - problem.h, 0.0) ** 2)
        assert ours <= best + 1e-10
        assert hard_rows_hold(result.command, a_prev)


# --- real-arm settings ---------------------------------------------------------------------------


def test_libfranka_settings_are_off_by_default_and_add_jerk_and_epsilons_on_request():
    assert JointLimits.franka().j_max is None and JointLimits().j_max is None
    real = JointLimits.franka(jerk=True, epsilon=LIBFRANKA_EPS)
    np.testing.assert_allclose(real.v_max, LIMITS.v_max - 1e-3)
    np.testing.assert_allclose(real.a_max, LIMITS.a_max - 1e-3)
    assert real.j_max is not None and real.j_max[1] == pytest.approx(3750.0 - 1e-3)
    assert not real.matches(LIMITS) and real.matches(JointLimits.franka(jerk=True, epsilon=1e-3))


def test_the_jerk_bound_holds_at_one_kilohertz():
    real = JointLimits.franka(jerk=True, epsilon=LIBFRANKA_EPS)
    config = FilterConfig(dt=0.001, barrier_gain=0.002)
    flt = SafetyFilter(real, config)
    assert "jerk" in flt._rows.kind_names
    rng = np.random.default_rng(2)
    q, a1, a2 = MID.copy(), np.zeros(N_JOINTS), np.zeros(N_JOINTS)
    for k in range(600):
        cmd = np.where((k // 50) % 2 == 0, 1.0, -1.0) * real.v_max * rng.uniform(0.5, 2.0)
        state = FilterState(q, a1, np.ones(2), np.zeros((2, N_JOINTS)), a_prev2=a2)
        a = flt(state, cmd).command
        assert violation(real, config, state, a) <= TOL
        assert np.all(np.abs(a - 2 * a1 + a2) <= real.j_max * config.dt**2 + TOL)
        q, a2, a1 = q + config.dt * a, a1, a
    assert flt.faults == 0


wild = st.one_of(
    st.floats(-5.0, 5.0),
    st.sampled_from([0.0, 5e-324, -1e9, 1e9, 1e12, -1e308, 1e308, np.nan, np.inf, -np.inf]),
)


@settings(max_examples=200, deadline=None)
@given(
    q_frac=st.lists(st.floats(-0.05, 1.05), min_size=7, max_size=7),  # up to 0.3 rad beyond
    a_prev=st.lists(
        st.floats(-3.0, 3.0) | st.sampled_from([1e300, np.nan]), min_size=7, max_size=7
    ),
    clearance=st.lists(st.floats(-0.05, 0.5), min_size=2, max_size=2),
    jac=st.lists(st.floats(-1.0, 1.0), min_size=14, max_size=14),
    command=st.lists(wild, min_size=7, max_size=7),
)
def test_any_state_and_command_give_a_finite_answer_within_the_hard_rows(
    q_frac, a_prev, clearance, jac, command
):
    q = LIMITS.q_min + np.array(q_frac) * (LIMITS.q_max - LIMITS.q_min)
    prev = np.array(a_prev)
    state = state_at(q, prev, CONFIG.table_margin + np.array(clearance), np.reshape(jac, (2, 7)))
    flt = SafetyFilter(LIMITS, CONFIG)
    result = flt(state, np.array(command))
    a = result.command
    assert np.all(np.isfinite(a)) and np.all(np.abs(a) <= LIMITS.v_max)
    if np.all(np.isfinite(prev)):
        assert hard_rows_hold(a, prev)
    recovering = any(name.startswith("recovery[") for name in result.active)
    if result.status is not FilterStatus.FAULT and not recovering:
        assert violation(LIMITS, CONFIG, state, a) <= TOL
