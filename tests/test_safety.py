"""Tests of the safety filter: limits hold for every state and command, or the filter fails safe."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import osqp
import pytest
import qpsolvers
from hypothesis import given, settings
from hypothesis import strategies as st

from robot.errors import RobotError, ShapeError
from robot.limits import N_JOINTS, JointLimits
from robot.safety import (
    BOX_KINDS,
    FilterConfig,
    FilterState,
    FilterStatus,
    SafetyFilter,
    violation,
)

LIMITS = JointLimits.franka()
CONFIG = FilterConfig()
TOL = 1e-9  # every limit, every row
SOLVER_TOL = 1e-6  # agreement with a second QP solver
REFERENCE_ROW_TOL = 1e-7  # rows at the second solver's answer (interior point: not exact)


# --- independent reference formulas -------------------------------------------------------------


def reference_kinds(q: np.ndarray, a_prev: np.ndarray, config: FilterConfig = CONFIG):
    """Lower and upper bounds of each box kind, straight from the formulas in DESIGN §4."""
    dt, a_max, v_max = config.dt, LIMITS.a_max, LIMITS.v_max
    q_hi = LIMITS.q_max - config.position_margin
    q_lo = LIMITS.q_min + config.position_margin
    d_hi, d_lo = q_hi - q, q - q_lo

    def stop(d: np.ndarray) -> np.ndarray:
        return a_max * (-dt + np.sqrt(dt**2 + 2.0 * np.maximum(d, 0.0) / a_max))

    lower = {
        "velocity": -v_max,
        "acceleration": a_prev - a_max * dt,
        "position": (q_lo - q) / dt,
        "braking": -stop(d_lo),
    }
    upper = {
        "velocity": v_max,
        "acceleration": a_prev + a_max * dt,
        "position": (q_hi - q) / dt,
        "braking": stop(d_hi),
    }
    return lower, upper


def reference_box(q: np.ndarray, a_prev: np.ndarray, config: FilterConfig = CONFIG):
    lower, upper = reference_kinds(q, a_prev, config)
    return np.max(list(lower.values()), axis=0), np.min(list(upper.values()), axis=0)


def random_state(
    rng: np.random.Generator,
    heights: tuple[float, float] = (10.0, 10.0),
    a_scale: float = 1.0,
    jac_scale: float = 0.5,
) -> FilterState:
    """A state inside the limits whose previous command meets velocity and braking bounds."""
    span = LIMITS.q_max - LIMITS.q_min - 2 * CONFIG.position_margin
    q = LIMITS.q_min + CONFIG.position_margin + rng.uniform(0.0, 1.0, N_JOINTS) * span
    lower, upper = reference_kinds(q, np.zeros(N_JOINTS))
    lo = np.maximum(lower["velocity"], lower["braking"])
    hi = np.minimum(upper["velocity"], upper["braking"])
    a_prev = np.clip(rng.normal(0.0, a_scale, N_JOINTS), lo, hi)
    jac_z = rng.uniform(-jac_scale, jac_scale, (2, N_JOINTS))
    return FilterState(q=q, a_prev=a_prev, heights=np.array(heights), jac_z=jac_z)


def quiet_state() -> FilterState:
    """Mid-range joints at rest, guarded points far above the table."""
    q = 0.5 * (LIMITS.q_min + LIMITS.q_max)
    jac_z = np.full((2, N_JOINTS), 0.1)
    return FilterState(q=q, a_prev=np.zeros(N_JOINTS), heights=np.array([1.0, 1.0]), jac_z=jac_z)


def replace(state: FilterState, **changes: np.ndarray) -> FilterState:
    fields = {"q": state.q, "a_prev": state.a_prev, "heights": state.heights}
    return FilterState(**{**fields, "jac_z": state.jac_z, **changes})


# --- the safety property ------------------------------------------------------------------------

unit = st.floats(0.0, 1.0)
wild = st.one_of(
    st.floats(-5.0, 5.0),
    st.floats(-1e6, 1e6),
    st.sampled_from([0.0, 1e-12, -1e-12, 1e6, -1e6, np.nan, np.inf, -np.inf]),
)


@settings(max_examples=200, deadline=None)
@given(
    q_frac=st.lists(unit, min_size=7, max_size=7),
    a_frac=st.lists(st.floats(-1.0, 1.0), min_size=7, max_size=7),
    clearance=st.lists(st.floats(0.0, 2.0), min_size=2, max_size=2),
    jac=st.lists(st.floats(-1.0, 1.0), min_size=14, max_size=14),
    command=st.lists(wild, min_size=7, max_size=7),
)
def test_filter_output_meets_every_limit_or_is_the_fail_safe(
    q_frac, a_frac, clearance, jac, command
):
    span = LIMITS.q_max - LIMITS.q_min - 2 * CONFIG.position_margin
    q = LIMITS.q_min + CONFIG.position_margin + np.array(q_frac) * span
    lower, upper = reference_kinds(q, np.zeros(N_JOINTS))
    lo = np.maximum(lower["velocity"], lower["braking"])
    hi = np.minimum(upper["velocity"], upper["braking"])
    frac = np.array(a_frac)
    a_prev = np.where(frac > 0, frac * hi, -frac * lo)
    heights = CONFIG.table_margin + np.array(clearance)
    state = FilterState(q, a_prev, heights, np.array(jac).reshape(2, N_JOINTS))
    cmd = np.array(command)
    flt = SafetyFilter(LIMITS, CONFIG)

    result = flt(state, cmd)

    if not np.all(np.isfinite(cmd)):
        assert result.status is FilterStatus.FAULT
    if result.status is FilterStatus.FAULT:
        np.testing.assert_array_equal(result.command, flt.fail_safe(state))
        assert result.fault and flt.faults == 1
    elif any(name.startswith("recovery[") for name in result.active):
        # the table rows cannot all be met from this state: the hard rows still hold
        a = result.command
        assert np.all(np.abs(a) <= LIMITS.v_max + TOL)
        assert np.all(np.abs(a - a_prev) <= LIMITS.a_max * CONFIG.dt + TOL)
    else:
        assert violation(LIMITS, CONFIG, state, result.command) <= TOL
        assert result.fault is None


# --- optimality against oracles ------------------------------------------------------------------


def test_filter_equals_the_box_clip_when_workspace_rows_are_inactive():
    rng = np.random.default_rng(1)
    flt = SafetyFilter(LIMITS, CONFIG)
    for _ in range(500):
        state = random_state(rng)
        cmd = rng.normal(0.0, 2.0, N_JOINTS) * rng.choice([0.01, 1.0, 10.0])
        lb, ub = reference_box(state.q, state.a_prev)
        result = flt(state, cmd)
        np.testing.assert_allclose(result.command, np.clip(cmd, lb, ub), rtol=0, atol=TOL)
    assert flt.faults == 0


def driving_into_table(rng: np.random.Generator) -> tuple[FilterState, np.ndarray]:
    """A state just above the margin and a command whose box clip violates the ee row."""
    state = random_state(rng, heights=(0.03 + rng.uniform(1e-4, 0.02), 1.0), a_scale=0.3)
    gamma_h = CONFIG.barrier_gain * (state.heights - CONFIG.table_margin)
    # Make a_prev itself meet the rows, so the QP is feasible (a = a_prev is a solution).
    descent = -CONFIG.dt * state.jac_z @ state.a_prev
    scale = min(1.0, float(np.min(np.where(descent > 0, gamma_h / np.maximum(descent, 1e-300), 1))))
    state = replace(state, a_prev=state.a_prev * scale)
    cmd = -rng.uniform(1.0, 5.0) * state.jac_z[0] / np.linalg.norm(state.jac_z[0])
    return state, cmd


SECOND_SOLVERS = {"daqp": {}, "clarabel": {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12}}


@pytest.mark.filterwarnings("ignore::qpsolvers.warnings.SparseConversionWarning")
@pytest.mark.parametrize("solver", sorted(SECOND_SOLVERS))
def test_filter_matches_a_second_solver_when_workspace_rows_bind(solver):
    rng = np.random.default_rng(2)
    flt = SafetyFilter(LIMITS, CONFIG)
    clamped_by_workspace = 0
    for _ in range(100):
        state, cmd = driving_into_table(rng)
        result = flt(state, cmd)
        assert result.status is FilterStatus.CLAMPED
        clamped_by_workspace += "workspace[ee]" in result.active
        problem = flt.build_problem(state, cmd)
        reference = qpsolvers.solve_problem(problem, solver=solver, **SECOND_SOLVERS[solver])
        assert reference.found
        np.testing.assert_allclose(result.command, reference.x, rtol=0, atol=SOLVER_TOL)
        assert violation(LIMITS, CONFIG, state, result.command) <= TOL
        assert violation(LIMITS, CONFIG, state, reference.x) <= REFERENCE_ROW_TOL
    assert clamped_by_workspace >= 90


def test_filter_gives_the_same_answers_without_the_exact_shortcut():
    rng = np.random.default_rng(3)
    fast = SafetyFilter(LIMITS, CONFIG)
    full = SafetyFilter(LIMITS, FilterConfig(exact_shortcut=False))
    compared = 0
    for k in range(300):
        state, cmd = driving_into_table(rng) if k % 2 else (random_state(rng), rng.normal(0, 2, 7))
        a, b = fast(state, cmd), full(state, cmd)
        if FilterStatus.FAULT in (a.status, b.status):
            # OSQP very rarely stops at max_iter ("solved inaccurate") on a near-degenerate vertex;
            # that must fail closed, and nothing else may fault on these feasible problems.
            assert all(r.fault.startswith("solver status") for r in (a, b) if r.fault)
            continue
        compared += 1
        assert a.status is b.status and a.active == b.active
        np.testing.assert_allclose(a.command, b.command, rtol=0, atol=1e-7)
        assert violation(LIMITS, CONFIG, state, b.command) <= TOL
    assert compared >= 297


def test_filter_without_shortcut_prints_nothing_when_no_row_is_active(capsys):
    flt = SafetyFilter(LIMITS, FilterConfig(exact_shortcut=False))
    state = quiet_state()
    for _ in range(5):
        flt(state, np.full(N_JOINTS, 0.01))
    assert capsys.readouterr().out == ""


# --- problem construction ------------------------------------------------------------------------


def test_build_problem_has_identity_cost_tightest_box_and_barrier_rows():
    rng = np.random.default_rng(4)
    flt = SafetyFilter(LIMITS, CONFIG)
    state = random_state(rng, heights=(0.05, 0.4))
    cmd = rng.normal(0, 1, N_JOINTS)
    problem = flt.build_problem(state, cmd)
    lb, ub = reference_box(state.q, state.a_prev)
    np.testing.assert_array_equal(problem.P, np.eye(N_JOINTS))
    np.testing.assert_array_equal(problem.q, -cmd)
    np.testing.assert_allclose(problem.lb, lb, rtol=0, atol=1e-12)
    np.testing.assert_allclose(problem.ub, ub, rtol=0, atol=1e-12)
    np.testing.assert_allclose(problem.G, -CONFIG.dt * state.jac_z, rtol=0, atol=0)
    h = CONFIG.barrier_gain * (state.heights - CONFIG.table_margin)
    np.testing.assert_allclose(problem.h, h, rtol=1e-15, atol=0)


def test_bounds_match_each_kind_of_the_reference_formulas():
    rng = np.random.default_rng(5)
    flt = SafetyFilter(LIMITS, CONFIG)
    for _ in range(50):
        state = random_state(rng)
        lower, upper = flt.bounds(state)
        ref_lower, ref_upper = reference_kinds(state.q, state.a_prev)
        for k, kind in enumerate(BOX_KINDS):
            np.testing.assert_allclose(lower[k], ref_lower[kind], rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(upper[k], ref_upper[kind], rtol=1e-12, atol=1e-12)


# --- fail-safe -----------------------------------------------------------------------------------


def test_fail_safe_brakes_every_joint_by_one_common_factor_at_the_acceleration_limit():
    flt = SafetyFilter(LIMITS, CONFIG)
    a_prev = np.array([2.0, -2.0, 0.1, -0.1, 0.0, 0.4, -0.41])
    step = LIMITS.a_max * CONFIG.dt  # 0.3, 0.15, 0.2, 0.25, 0.3, 0.4, 0.4
    # joint 2 allows the least relative change: 0.15 / 2.0, so every joint keeps 92.5 %
    expected = (1.0 - step[1] / 2.0) * a_prev
    state = replace(quiet_state(), a_prev=a_prev)
    np.testing.assert_allclose(flt.fail_safe(state), expected, rtol=0, atol=1e-15)
    # a previous command far above v_max is read clipped: the answer never exceeds v_max
    huge = replace(quiet_state(), a_prev=np.full(N_JOINTS, 1e300))
    out = flt.fail_safe(huge)
    assert np.all(np.abs(out) <= LIMITS.v_max)


def test_fail_safe_zeroes_joints_with_a_non_finite_previous_command():
    flt = SafetyFilter(LIMITS, CONFIG)
    state = replace(quiet_state(), a_prev=np.array([np.nan, np.inf, -np.inf, 1, 0, 0, 0]))
    out = flt.fail_safe(state)
    np.testing.assert_array_equal(out[:3], 0.0)
    assert out[3] == pytest.approx(1.0 - LIMITS.a_max[3] * CONFIG.dt)
    state = replace(quiet_state(), a_prev=np.full(N_JOINTS, np.nan))
    np.testing.assert_array_equal(flt.fail_safe(state), np.zeros(N_JOINTS))


@pytest.mark.parametrize("joint", range(N_JOINTS))
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_repeated_fail_safe_from_the_braking_bound_stays_inside_the_limits(joint, side):
    flt = SafetyFilter(LIMITS, CONFIG)
    q_hi = LIMITS.q_max - CONFIG.position_margin
    q_lo = LIMITS.q_min + CONFIG.position_margin
    q = 0.5 * (LIMITS.q_min + LIMITS.q_max)
    q[joint] = q_hi[joint] - 0.3 if side > 0 else q_lo[joint] + 0.3
    lower, upper = reference_kinds(q, np.zeros(N_JOINTS))
    a = np.zeros(N_JOINTS)
    a[joint] = upper["braking"][joint] if side > 0 else lower["braking"][joint]
    for _ in range(200):  # a is the command just sent; the arm tracks it for one period
        q = q + CONFIG.dt * a
        assert np.all(q <= q_hi + 1e-12) and np.all(q >= q_lo - 1e-12)
        a = flt.fail_safe(replace(quiet_state(), q=q, a_prev=a))
    assert np.all(a == 0.0)


# --- status and bookkeeping ----------------------------------------------------------------------


def test_filter_passes_a_command_that_binds_nothing_unchanged():
    flt = SafetyFilter(LIMITS, CONFIG)
    cmd = np.full(N_JOINTS, 0.01)
    result = flt(quiet_state(), cmd)
    assert result.status is FilterStatus.PASS and result.active == () and result.fault is None
    np.testing.assert_array_equal(result.command, cmd)
    assert result.command is not cmd and result.solve_us > 0


def near_upper_limit(joint: int, gap: float) -> np.ndarray:
    q = 0.5 * (LIMITS.q_min + LIMITS.q_max)
    q[joint] = LIMITS.q_max[joint] - CONFIG.position_margin - gap
    return q


@pytest.mark.parametrize(
    ("a_prev", "q", "cmd", "name"),
    [
        ({2: LIMITS.v_max[2] - 0.01}, None, {2: 10.0}, "velocity[2]"),
        ({}, None, {1: 1.0}, "acceleration[1]"),
        ({}, None, {4: -1.0}, "acceleration[4]"),
        ({}, near_upper_limit(3, 1e-3), {3: 2.0}, "braking[3]"),
        ({}, near_upper_limit(3, -1e-3), {}, "position[3]"),
    ],
)
def test_filter_names_the_box_row_that_clamped_the_command(a_prev, q, cmd, name):
    base = quiet_state()
    prev, command = np.zeros(N_JOINTS), np.zeros(N_JOINTS)
    for i, v in a_prev.items():
        prev[i] = v
    for i, v in cmd.items():
        command[i] = v
    state = replace(base, a_prev=prev, q=base.q if q is None else q)
    result = SafetyFilter(LIMITS, CONFIG)(state, command)
    assert result.status is FilterStatus.CLAMPED
    assert name in result.active and len(result.active) == 1


def test_filter_names_the_workspace_row_that_clamped_the_command():
    state = replace(quiet_state(), heights=np.array([0.031, 1.0]))
    cmd = -2.0 * state.jac_z[0]
    result = SafetyFilter(LIMITS, CONFIG)(state, cmd)
    assert result.status is FilterStatus.CLAMPED and "workspace[ee]" in result.active
    assert "workspace[wrist]" not in result.active
    assert violation(LIMITS, CONFIG, state, result.command) <= TOL


nan7 = np.full(N_JOINTS, np.nan)


@pytest.mark.parametrize(
    ("changes", "cmd", "reason"),
    [
        ({}, np.array([0, 0, np.nan, 0, 0, 0, 0]), "non-finite command"),
        ({}, np.array([0, 0, 0, np.inf, 0, 0, 0]), "non-finite command"),
        ({"q": nan7}, np.zeros(N_JOINTS), "non-finite state: q"),
        ({"a_prev": nan7}, np.zeros(N_JOINTS), "non-finite state: a_prev"),
        ({"heights": np.array([1.0, np.inf])}, np.zeros(N_JOINTS), "non-finite state: heights"),
        ({"jac_z": np.full((2, N_JOINTS), np.nan)}, np.zeros(N_JOINTS), "state: jac_z"),
    ],
)
def test_filter_faults_with_a_reason_and_returns_the_fail_safe(changes, cmd, reason):
    flt = SafetyFilter(LIMITS, CONFIG)
    state = replace(quiet_state(), **changes)
    result = flt(state, cmd)
    assert result.status is FilterStatus.FAULT and result.active == ()
    assert reason in result.fault
    np.testing.assert_array_equal(result.command, flt.fail_safe(state))
    assert flt.faults == 1


class FakeSolver:
    """Stands in for the filter's OSQP object and answers what it is told to."""

    def __init__(self, x=None, status=osqp.SolverStatus.OSQP_SOLVED, message="solved", error=None):
        self.x, self.status, self.message, self.error = x, status, message, error

    def update(self, **kwargs):
        pass

    def warm_start(self, **kwargs):
        pass

    def solve(self, **kwargs):
        if self.error is not None:
            raise self.error
        info = SimpleNamespace(status_val=int(self.status), status=self.message, status_polish=1)
        return SimpleNamespace(x=self.x, info=info)


def test_a_persistent_solver_that_does_not_deliver_is_retried_before_any_fault(monkeypatch):
    flt = SafetyFilter(LIMITS, CONFIG)
    state = replace(quiet_state(), heights=np.array([0.031, 1.0]))
    cmd = -2.0 * state.jac_z[0]  # the clip violates workspace[ee], so the solver runs
    expected = SafetyFilter(LIMITS, CONFIG)(state, cmd).command
    fakes = [
        FakeSolver(np.zeros(7), osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE, "primal infeasible"),
        FakeSolver(np.zeros(7), osqp.SolverStatus.OSQP_SOLVED_INACCURATE, "solved inaccurate"),
        FakeSolver(cmd.copy()),  # "solved", but x is the raw command
        FakeSolver(np.full(7, np.nan)),
        FakeSolver(error=RuntimeError("boom")),
    ]
    for count, fake in enumerate(fakes, start=1):
        monkeypatch.setattr(flt._qp, "osqp", fake)
        result = flt(state, cmd)
        assert result.status is FilterStatus.CLAMPED and result.fault is None
        np.testing.assert_allclose(result.command, expected, rtol=0, atol=1e-9)
        assert violation(LIMITS, CONFIG, state, result.command) <= TOL
        assert flt.retries == count and flt.faults == 0


def test_filter_faults_to_the_braking_command_when_every_solver_fails(monkeypatch):
    from robot.safety import filter as filter_module
    from robot.safety.solver import SolverFault

    def fail(*args, **kwargs):
        raise SolverFault("solver status: stand-in")

    flt = SafetyFilter(LIMITS, CONFIG)
    monkeypatch.setattr(flt._qp, "osqp", FakeSolver(error=RuntimeError("boom")))
    monkeypatch.setattr(flt._qp, "fresh", fail)
    monkeypatch.setattr(filter_module, "daqp_qp", fail)
    monkeypatch.setattr(filter_module, "recovery_qp", fail)
    a_prev = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    state = replace(quiet_state(), heights=np.array([0.031, 1.0]), a_prev=a_prev)
    cmd = -2.0 * state.jac_z[0]
    result = flt(state, cmd)
    assert result.status is FilterStatus.FAULT and "boom" in result.fault
    assert "stand-in" in result.fault
    np.testing.assert_array_equal(result.command, flt.fail_safe(state))
    assert not np.array_equal(result.command, cmd)
    assert flt.faults == 1
    flt.reset()
    assert flt.faults == 0


def test_reset_zeroes_the_fault_counter():
    flt = SafetyFilter(LIMITS, CONFIG)
    for _ in range(3):
        flt(quiet_state(), nan7)
    assert flt.faults == 3
    flt.reset()
    assert flt.faults == 0
    assert flt(quiet_state(), np.zeros(N_JOINTS)).status is FilterStatus.PASS


def test_results_do_not_share_memory_with_later_calls():
    flt = SafetyFilter(LIMITS, CONFIG)
    first = flt(quiet_state(), np.full(N_JOINTS, 5.0))
    kept = first.command.copy()
    flt(quiet_state(), np.full(N_JOINTS, -5.0))
    np.testing.assert_array_equal(first.command, kept)


@pytest.mark.parametrize(
    ("changes", "cmd", "expected"),
    [
        ({"q": np.zeros(6)}, np.zeros(7), r"q: expected shape \(7,\), got \(6,\)"),
        ({"a_prev": np.zeros((7, 1))}, np.zeros(7), r"a_prev: expected shape \(7,\)"),
        ({"heights": np.zeros(3)}, np.zeros(7), r"heights: expected shape \(2,\), got \(3,\)"),
        ({"jac_z": np.zeros((1, 7))}, np.zeros(7), r"jac_z: expected shape \(2, 7\), got \(1, 7\)"),
        ({}, np.zeros(8), r"command: expected shape \(7,\), got \(8,\)"),
    ],
)
def test_wrong_shapes_raise_shape_error(changes, cmd, expected):
    flt = SafetyFilter(LIMITS, CONFIG)
    with pytest.raises(ShapeError, match=expected):
        flt(replace(quiet_state(), **changes), cmd)
    assert flt.faults == 0


@pytest.mark.parametrize(
    "kwargs",
    [{"dt": 0.0}, {"barrier_gain": 0.0}, {"barrier_gain": 1.5}, {"guarded_points": ("ee", "ee")}],
)
def test_invalid_config_is_rejected(kwargs):
    with pytest.raises(RobotError):
        FilterConfig(**kwargs)


# --- closed loop ---------------------------------------------------------------------------------


def adversarial_commands(rng: np.random.Generator, steps: int) -> np.ndarray:
    """Full speed into each joint limit in turn, then bang-bang and random huge commands."""
    commands = np.zeros((steps, N_JOINTS))
    phase = steps // 2 // (2 * N_JOINTS)
    for k in range(2 * N_JOINTS):
        commands[k * phase : (k + 1) * phase, k // 2] = 10.0 if k % 2 == 0 else -10.0
    tail = np.arange(2 * N_JOINTS * phase, steps)
    bang = np.where(tail[:, None] % 2 == 0, 1.0, -1.0) * LIMITS.v_max
    random = rng.normal(0.0, 3.0, (tail.size, N_JOINTS)) * rng.choice([1, 1e3], (tail.size, 1))
    commands[tail] = np.where((tail // 50 % 2 == 0)[:, None], bang, random)
    return commands


def test_closed_loop_rollout_never_leaves_the_limits():
    rng = np.random.default_rng(6)
    flt = SafetyFilter(LIMITS, CONFIG)
    state = quiet_state()
    q, a_prev = state.q.copy(), np.zeros(N_JOINTS)
    for cmd in adversarial_commands(rng, 2000):
        result = flt(replace(state, q=q, a_prev=a_prev), cmd)
        a = result.command
        assert np.all(np.abs(a) <= LIMITS.v_max + TOL)
        assert np.all(np.abs(a - a_prev) <= LIMITS.a_max * CONFIG.dt + TOL)
        q = q + CONFIG.dt * a
        assert np.all(q >= LIMITS.q_min) and np.all(q <= LIMITS.q_max)
        a_prev = a
    assert flt.faults == 0


def test_closed_loop_rollout_keeps_guarded_points_above_the_table():
    # Keeping the barrier feasible under acceleration limits needs roughly
    # gamma * v_max <= a_max * dt on every joint (gamma <= 0.069 for Franka's limits).
    config = FilterConfig(barrier_gain=0.05)
    assert np.all(config.barrier_gain * LIMITS.v_max <= LIMITS.a_max * config.dt)
    rng = np.random.default_rng(7)
    flt = SafetyFilter(LIMITS, config)
    q, a_prev = quiet_state().q.copy(), np.zeros(N_JOINTS)
    heights = np.array([1.0, 1.5])
    jac_z = rng.uniform(-0.5, 0.5, (2, N_JOINTS))
    for k in range(2000):
        phase = (k // 100) % 3  # full speed down on the ee, then on the wrist, then random
        cmd = -10.0 * np.sign(jac_z[phase]) * LIMITS.v_max if phase < 2 else rng.normal(0, 2, 7)
        state = FilterState(q, a_prev, heights, jac_z)
        result = flt(state, cmd)
        assert violation(LIMITS, config, state, result.command) <= TOL
        heights = heights + config.dt * jac_z @ result.command  # exact for a constant Jacobian
        q, a_prev = q + config.dt * result.command, result.command
        assert np.all(heights >= config.table_margin - TOL)
    assert flt.faults == 0


@pytest.mark.parametrize("points", [(), ("ee",), ("ee", "wrist", "elbow")])
def test_filter_handles_any_number_of_guarded_points(points):
    config = FilterConfig(guarded_points=points)
    flt = SafetyFilter(LIMITS, config)
    m = len(points)
    state = FilterState(quiet_state().q, np.zeros(7), np.full(m, 0.031), np.full((m, 7), 0.1))
    result = flt(state, np.full(N_JOINTS, -3.0))
    assert result.status is FilterStatus.CLAMPED
    assert violation(LIMITS, config, state, result.command) <= TOL
    assert all(f"workspace[{p}]" in result.active for p in points)


def test_a_barrier_gain_the_acceleration_limits_cannot_honour_is_refused():
    # Franka: min(a_max dt / v_max) = 7.5 * 0.02 / 2.175 = 0.069 (joint 2)
    with pytest.raises(RobotError, match="exceeds min\\(a_max dt / v_max\\) = 0.069"):
        SafetyFilter(LIMITS, FilterConfig(barrier_gain=0.1))
    SafetyFilter(JointLimits.franka(velocity_scale=0.5), FilterConfig(barrier_gain=0.1))
