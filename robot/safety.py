"""Safety filter: the closest joint-velocity command that keeps every hard limit.

Every control step solves the quadratic program

    min_a ||a - a_cmd||^2
    s.t.  lb <= a <= ub                            (velocity, acceleration, position, braking)
          -dt J_k a <= gamma (h_k - table_margin)  (one barrier row per guarded point k)

The four box kinds are intersected per joint. The braking bound keeps the *stopping* position
``q + dt a + a|a| / (2 A)`` inside the margined limits (``A`` the acceleration limit); solved for
``a`` it reads ``a <= A (-dt + sqrt(dt^2 + 2 max(d, 0) / A))``, ``d`` the distance to the upper
limit, mirrored for the lower. It is what makes the fail-safe safe: if the previous command ``a``
met it and was tracked exactly, the arm is at ``q' = q + dt a`` and decelerating to
``a' = a - A dt`` gives ``q' + dt a' + a'^2 / (2A) = q + dt a + a^2 / (2A) - A dt^2 / 2``, still
inside; below ``A dt`` the fail-safe stops (``a' = 0``) at ``q' <= q_max``. So along a filtered
trajectory the box is never empty and repeated fail-safes come to rest inside the limits.

The barrier rows stay feasible by the same kind of argument when ``gamma v_max <= A dt`` on every
joint: a guarded point that met its row at the previous step and moves as linearized can always
meet it again by slowing the whole previous command by the fraction ``gamma``, a change the
acceleration box allows. For Franka's limits this needs gamma <= 0.069 (joint 2), so the default
is 0.05 and a larger gain is refused at construction. With gamma = 0.2 a full-speed descent
towards the table needed more slowing than the box allows, the QP was infeasible, and the
fail-safe's joint-space braking let the point sink 1.3 cm below the table top.

With an identity Hessian the box-only optimum is ``clip(a_cmd, lb, ub)``; when that point also
meets the barrier rows it is the exact optimum of the full QP and OSQP is skipped. Otherwise a
persistent OSQP problem is updated and solved with polishing, and its answer is clipped into the
box and verified row by row. Anything unexpected fails closed to :meth:`SafetyFilter.fail_safe`.
"""

from __future__ import annotations

import contextlib
import enum
import io
import math
from dataclasses import dataclass
from itertools import chain
from operator import mul
from time import perf_counter_ns

import numpy as np
import osqp
import qpsolvers
import scipy.sparse as sp

from robot.errors import RobotError, ShapeError
from robot.limits import N_JOINTS, JointLimits

BOX_KINDS = ("velocity", "acceleration", "position", "braking")
"""Order of the box kinds in :meth:`SafetyFilter.bounds`."""

_ACTIVE_TOL = 1e-9  # [rad/s] or [m]: distance under which a row counts as binding
_OSQP_INF = 1e30  # OSQP's infinity
_POLISH_NO_ACTIVE_SET = 2  # OSQP_POLISH_NO_ACTIVE_SET_FOUND (C API; not exported to Python)


@dataclass(frozen=True)
class FilterConfig:
    """Settings of the safety filter.

    Attributes:
        dt: Control period [s].
        position_margin: Distance kept from Franka's position limits [rad].
        table_margin: Minimum height of the guarded points above the table top [m].
        barrier_gain: Discrete barrier gain gamma in (0, 1]: a guarded point may close at most this
            fraction of its remaining clearance per step.
        eps: OSQP absolute and relative tolerance.
        tolerance: Largest residual accepted on any constraint row [rad/s] or [m].
        exact_shortcut: Skip OSQP when the box clip already meets the barrier rows.
        guarded_points: Names of the points kept above the table, in the row order of ``jac_z``.
    """

    dt: float = 0.02
    position_margin: float = 0.02
    table_margin: float = 0.03
    barrier_gain: float = 0.05
    eps: float = 1e-7
    tolerance: float = 1e-9
    exact_shortcut: bool = True
    guarded_points: tuple[str, ...] = ("ee", "wrist")

    def __post_init__(self) -> None:
        """Reject settings that make the filter meaningless."""
        if not (self.dt > 0 and self.eps > 0 and self.tolerance > 0):
            raise RobotError("FilterConfig: dt, eps and tolerance must be positive")
        if not (self.position_margin >= 0 and self.table_margin >= 0):
            raise RobotError("FilterConfig: margins must be non-negative")
        if not (0.0 < self.barrier_gain <= 1.0):
            raise RobotError(
                f"FilterConfig.barrier_gain must be in (0, 1], got {self.barrier_gain}"
            )
        if len(set(self.guarded_points)) != len(self.guarded_points):
            raise RobotError(f"FilterConfig.guarded_points repeats a name: {self.guarded_points}")


@dataclass(frozen=True)
class FilterState:
    """What the filter needs to know about the arm at one step.

    Attributes:
        q: Joint positions, shape (7,) [rad].
        a_prev: Joint velocity commanded at the previous step, shape (7,) [rad/s].
        heights: Heights of the guarded points above the table top, shape (m,) [m].
        jac_z: z-rows of the guarded points' linear Jacobians, shape (m, 7) [m/rad].
    """

    q: np.ndarray
    a_prev: np.ndarray
    heights: np.ndarray
    jac_z: np.ndarray


class FilterStatus(enum.IntEnum):
    """Outcome of one filter call."""

    PASS = 0  # command unchanged
    CLAMPED = 1  # command modified by the constraints
    FAULT = 2  # fail-safe command used


@dataclass(frozen=True, slots=True)
class FilterResult:
    """Answer of one filter call.

    Attributes:
        command: The safe joint velocity, shape (7,) [rad/s].
        status: Whether the command passed, was clamped, or was replaced by the fail-safe.
        active: Names of the binding rows, e.g. ``"velocity[3]"`` or ``"workspace[ee]"``.
        solve_us: Wall time of the call [us].
        fault: Reason of the fault when ``status`` is FAULT, else None.
    """

    command: np.ndarray
    status: FilterStatus
    active: tuple[str, ...]
    solve_us: float
    fault: str | None


def violation(
    limits: JointLimits, config: FilterConfig, state: FilterState, a: np.ndarray
) -> float:
    """Largest violation of any constraint row by the command ``a``, from the physical forms.

    Box rows are in [rad/s] (velocity, acceleration) or [rad] (position, stopping position);
    workspace rows in [m]. Non-finite input counts as an infinite violation.

    Returns:
        0.0 when ``a`` is feasible, else the largest violation.
    """
    a, q = np.asarray(a, dtype=float), np.asarray(state.q, dtype=float)
    if not np.all(np.isfinite(a)):
        return float("inf")
    dt, margin = config.dt, config.position_margin
    lo, hi = limits.q_min + margin, limits.q_max - margin
    q_next = q + dt * a
    q_stop = q_next + a * np.abs(a) / (2.0 * limits.a_max)
    h = np.asarray(state.heights, dtype=float)
    h_next = h + dt * (np.asarray(state.jac_z, dtype=float) @ a)
    floor = config.table_margin + (1.0 - config.barrier_gain) * (h - config.table_margin)
    rows = (
        np.abs(a) - limits.v_max,
        np.abs(a - state.a_prev) - limits.a_max * dt,
        q_next - hi,
        lo - q_next,
        q_stop - hi,
        lo - q_stop,
        floor - h_next,
    )
    worst = float(np.max(np.concatenate(rows), initial=0.0))
    return worst if np.isfinite(worst) else float("inf")


class _Discard(io.TextIOBase):
    """A text sink that drops everything written to it."""

    def write(self, s: str) -> int:
        return len(s)


class SafetyFilter:
    """Projects joint-velocity commands onto the safe set, failing closed.

    The per-step work on 7 joints is a few dozen float operations, so the hot path runs on Python
    floats (a numpy call costs more than the arithmetic it would vectorize); OSQP only runs when
    the box clip violates a barrier row. A filter keeps scratch state: do not share it between
    threads.

    Attributes:
        limits: Joint limits of the arm.
        config: Filter settings.
    """

    def __init__(self, limits: JointLimits | None = None, config: FilterConfig | None = None):
        """Precompute per-joint constants and set up the persistent OSQP problem.

        Args:
            limits: Joint limits; Franka's unscaled limits when None.
            config: Filter settings; the defaults when None.

        Raises:
            RobotError: If the position margin leaves no room between the limits.
        """
        self.limits = lim = limits if limits is not None else JointLimits.franka()
        self.config = cfg = config if config is not None else FilterConfig()
        n, m = N_JOINTS, len(cfg.guarded_points)
        ratio = float(np.min(lim.a_max * cfg.dt / lim.v_max))
        if cfg.barrier_gain > ratio:
            raise RobotError(
                f"FilterConfig.barrier_gain={cfg.barrier_gain} exceeds min(a_max dt / v_max) = "
                f"{ratio:.3f}: the table barrier could become infeasible under the "
                "acceleration limits"
            )
        q_hi, q_lo = lim.q_max - cfg.position_margin, lim.q_min + cfg.position_margin
        if np.any(q_lo > q_hi):
            raise RobotError("FilterConfig.position_margin leaves no room between the limits")
        self._a_dt = (lim.a_max * cfg.dt).tolist()  # [rad/s] velocity change allowed per step
        # Per joint: margined limits [rad], v_max [rad/s], a_max dt [rad/s], 2 a_max [rad/s^2].
        consts = (q_hi, q_lo, lim.v_max, lim.a_max * cfg.dt, 2.0 * lim.a_max)
        self._joints = list(zip(*(c.tolist() for c in consts), strict=True))
        self._m, self._names = m, tuple(f"workspace[{p}]" for p in cfg.guarded_points)
        # Scratch of the last call: tightest bounds, bounds of every kind, barrier-row slacks.
        self._lb, self._ub = [0.0] * n, [0.0] * n
        self._kinds: list[tuple[tuple[float, ...], tuple[float, ...]]] = [((), ())] * n
        self._slack = [0.0] * m
        # OSQP: P = I, A = [I; -dt J] with a fully dense J block, so column j of A holds 1 + m
        # entries and the view _ax_j[j, k] maps J[k, j] to its slot in A's CSC data vector.
        rows = np.column_stack([np.arange(n), np.tile(np.arange(n, n + m), (n, 1))])
        a_mat = sp.csc_matrix(
            (np.ones(rows.size), rows.ravel(), np.arange(0, rows.size + 1, 1 + m)), shape=(n + m, n)
        )
        self._ax = a_mat.data.copy()
        self._ax_j = self._ax.reshape(n, 1 + m)[:, 1:]
        self._l, self._u = np.full(n + m, -_OSQP_INF), np.full(n + m, _OSQP_INF)
        self._qvec = np.zeros(n)
        self._solver = osqp.OSQP()
        self._solver.setup(
            sp.identity(n, format="csc"),
            self._qvec,
            a_mat,
            self._l,
            self._u,
            verbose=False,
            polishing=True,
            warm_starting=True,
            eps_abs=cfg.eps,
            eps_rel=cfg.eps,
        )
        self._solved = int(osqp.SolverStatus.OSQP_SOLVED)
        self._quiet = contextlib.redirect_stdout(_Discard())
        self._faults = 0

    @property
    def faults(self) -> int:
        """Number of faults since construction or the last :meth:`reset`."""
        return self._faults

    def reset(self) -> None:
        """Zero the fault counter and the solver's warm start."""
        self._faults = 0
        self._solver.warm_start(x=np.zeros(N_JOINTS), y=np.zeros(N_JOINTS + self._m))

    def bounds(self, state: FilterState) -> tuple[np.ndarray, np.ndarray]:
        """Per-kind box bounds on the command.

        Returns:
            ``(lower, upper)``, each of shape (4, 7) [rad/s], rows in :data:`BOX_KINDS` order.
        """
        q, a_prev, _, _ = self._checked_state(state)
        self._box(q.tolist(), a_prev.tolist())
        lower, upper = zip(*self._kinds, strict=True)
        return np.array(lower).T, np.array(upper).T

    def build_problem(self, state: FilterState, command: np.ndarray) -> qpsolvers.Problem:
        """The filter's QP in qpsolvers form, for inspection and cross-checks.

        The cost is ``0.5 a^T P a + q^T a`` with ``P = I`` and ``q = -command``, which is
        ``0.5 ||a - command||^2`` up to a constant. ``lb`` and ``ub`` are the tightest box kinds;
        ``G a <= h`` are the barrier rows, ``G = -dt J`` and ``h = gamma (heights - table_margin)``.
        """
        _, _, heights, jac_z = self._checked_state(state)
        cmd = _checked(command, "command", (N_JOINTS,))
        lower, upper = self.bounds(state)
        cfg = self.config
        return qpsolvers.Problem(
            P=np.eye(N_JOINTS),
            q=-cmd,
            G=-cfg.dt * jac_z,
            h=cfg.barrier_gain * (heights - cfg.table_margin),
            lb=lower.max(axis=0),
            ub=upper.min(axis=0),
        )

    def fail_safe(self, state: FilterState) -> np.ndarray:
        """Decelerate every joint toward rest at its acceleration limit, never past zero.

        Returns:
            ``sign(a_prev) * max(|a_prev| - a_max dt, 0)`` [rad/s]; 0 for joints whose previous
            command is not finite.
        """
        a_prev = _checked(state.a_prev, "FilterState.a_prev", (N_JOINTS,))
        a = np.where(np.isfinite(a_prev), a_prev, 0.0)
        return np.sign(a) * np.maximum(np.abs(a) - np.array(self._a_dt), 0.0)

    def filter(self, state: FilterState, command: np.ndarray) -> FilterResult:
        """Return the safe command closest to ``command``.

        Args:
            state: The arm's current state.
            command: Requested joint velocity, shape (7,) [rad/s].

        Returns:
            The filtered command and its status; on a fault, the fail-safe command.

        Raises:
            ShapeError: If an array has the wrong shape (a programming error, not a fault).
        """
        t0 = perf_counter_ns()
        q, a_prev, heights, jac_z = self._checked_state(state)
        cmd = _checked(command, "command", (N_JOINTS,))
        cs, qs, ps = cmd.tolist(), q.tolist(), a_prev.tolist()
        hs, js = heights.tolist(), jac_z.tolist()
        if not all(map(math.isfinite, cs)):
            return self._fault(state, "non-finite command", t0)
        if not all(map(math.isfinite, chain(qs, ps, hs, *js))):
            fields = {"q": q, "a_prev": a_prev, "heights": heights, "jac_z": jac_z}
            bad = [name for name, arr in fields.items() if not np.isfinite(arr).all()]
            return self._fault(state, f"non-finite state: {', '.join(bad)}", t0)
        lb, ub, empty = self._box(qs, ps)
        if empty >= 0:
            return self._fault(state, f"infeasible box: joint {empty}", t0)
        # With lb <= ub this clip meets every box row exactly; only the barrier rows can fail.
        xs = [hi if c > hi else lo if c < lo else c for c, lo, hi in zip(cs, lb, ub, strict=True)]
        gain, margin = self.config.barrier_gain, self.config.table_margin
        rhs = [gain * (h - margin) for h in hs]  # barrier rows: -dt J a <= rhs  [m]
        if not (self.config.exact_shortcut and self._barrier(xs, js, rhs) >= 0.0):
            try:
                xs = self._solve(cmd, jac_z, rhs)
            except _SolverFault as err:
                return self._fault(state, str(err), t0)
            worst, row = self._worst_row(xs, js, rhs)
            if not worst >= -self.config.tolerance:
                return self._fault(state, f"residual {-worst:.1e} on {self._row_name(row)}", t0)
        x = np.array(xs)
        if xs == cs:
            return FilterResult(x, FilterStatus.PASS, (), (perf_counter_ns() - t0) * 1e-3, None)
        active = self._active(xs, cs)
        return FilterResult(x, FilterStatus.CLAMPED, active, (perf_counter_ns() - t0) * 1e-3, None)

    __call__ = filter

    def _checked_state(
        self, state: FilterState
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return (
            _checked(state.q, "FilterState.q", (N_JOINTS,)),
            _checked(state.a_prev, "FilterState.a_prev", (N_JOINTS,)),
            _checked(state.heights, "FilterState.heights", (self._m,)),
            _checked(state.jac_z, "FilterState.jac_z", (self._m, N_JOINTS)),
        )

    def _box(self, qs: list[float], ps: list[float]) -> tuple[list[float], list[float], int]:
        """Bounds of every kind on every joint, kept in ``_kinds``.

        The braking bound ``A (-dt + sqrt(dt^2 + 2 d / A))`` is evaluated as
        ``2 A d / (A dt + sqrt((A dt)^2 + 2 A d))``, which does not cancel for small ``d``.

        Returns:
            The tightest ``(lb, ub)`` [rad/s] and the first joint with ``lb > ub`` (-1 if none).
        """
        lb, ub, kinds, inv_dt, empty = self._lb, self._ub, self._kinds, 1.0 / self.config.dt, -1
        sqrt = math.sqrt
        for i, (q_hi, q_lo, v, adt, two_a) in enumerate(self._joints):
            up, down, p = q_hi - qs[i], qs[i] - q_lo, ps[i]  # [rad] to the margined limits
            s_up = two_a * up if up > 0.0 else 0.0
            s_down = two_a * down if down > 0.0 else 0.0
            upper = (v, p + adt, up * inv_dt, s_up / (adt + sqrt(adt * adt + s_up)))
            lower = (-v, p - adt, -down * inv_dt, -s_down / (adt + sqrt(adt * adt + s_down)))
            kinds[i] = (lower, upper)
            lb[i], ub[i] = max(lower), min(upper)
            if lb[i] > ub[i] and empty < 0:
                empty = i
        return lb, ub, empty

    def _barrier(self, xs: list[float], js: list[list[float]], rhs: list[float]) -> float:
        """Fill ``_slack`` with ``dt J_k x + rhs_k`` [m] and return the smallest (inf if none)."""
        dt, slack = self.config.dt, self._slack
        for k in range(self._m):
            slack[k] = dt * sum(map(mul, js[k], xs)) + rhs[k]
        return min(slack, default=math.inf)

    def _worst_row(
        self, xs: list[float], js: list[list[float]], rhs: list[float]
    ) -> tuple[float, int]:
        """Smallest slack over every row at ``xs`` and the row's index (NaN beats everything).

        Rows 0-6 are the joint boxes (``min(x - lb, ub - x)`` [rad/s]), then the barrier rows.
        """
        worst, row = math.inf, -1
        for i, (x, lo, hi) in enumerate(zip(xs, self._lb, self._ub, strict=True)):
            s = min(x - lo, hi - x)
            if not s >= worst:
                worst, row = s, i
                if s != s:
                    return s, i
        self._barrier(xs, js, rhs)
        for k, s in enumerate(self._slack):
            if not s >= worst:
                worst, row = s, N_JOINTS + k
                if s != s:
                    return s, row
        return worst, row

    def _row_name(self, row: int) -> str:
        return f"box[{row}]" if row < N_JOINTS else self._names[row - N_JOINTS]

    def _solve(self, cmd: np.ndarray, jac_z: np.ndarray, rhs: list[float]) -> list[float]:
        """Solve the full QP with the persistent OSQP problem; return x clipped into the box."""
        n = N_JOINTS
        np.multiply(jac_z.T, -self.config.dt, out=self._ax_j)
        self._l[:n] = self._lb
        self._u[:n] = self._ub
        self._u[n:] = rhs
        np.negative(cmd, out=self._qvec)
        try:
            self._solver.update(q=self._qvec, l=self._l, u=self._u, Ax=self._ax)
            with self._quiet:  # osqp 1.x prints "Polishing not needed" whatever verbose says
                res = self._solver.solve(raise_error=False)
            status, message = int(res.info.status_val), str(res.info.status)
            # With no active row OSQP skips polishing and leaves the eps-accurate ADMM iterate;
            # the reduced KKT system it would solve is then P x = -q, i.e. x = command.
            exact = int(res.info.status_polish) == _POLISH_NO_ACTIVE_SET
            x = cmd if exact else np.asarray(res.x, dtype=float)
        except Exception as err:  # whatever goes wrong inside the solver must fail closed
            raise _SolverFault(f"solver error: {type(err).__name__}: {err}") from err
        if status != self._solved:
            self._solver.warm_start(x=np.zeros(n), y=np.zeros(n + self._m))
            raise _SolverFault(f"solver status: {message}")
        if x.shape != (n,):
            raise _SolverFault(f"solver returned shape {x.shape}")
        # max(v, lo) returns v when v is NaN (only a larger later argument replaces the first),
        # so a NaN answer stays NaN here and fails the verification.
        box = zip(x.tolist(), self._lb, self._ub, strict=True)
        return [min(max(v, lo), hi) for v, lo, hi in box]

    def _active(self, xs: list[float], cs: list[float]) -> tuple[str, ...]:
        """Names of the rows that hold the answer away from the command, box kinds first."""
        tol = _ACTIVE_TOL
        hits: list[list[int]] = [[] for _ in BOX_KINDS]
        for i, (x, c, lo, hi) in enumerate(zip(xs, cs, self._lb, self._ub, strict=True)):
            if c > x + tol and x >= hi - tol:
                side, bound = 1, hi
            elif c < x - tol and x <= lo + tol:
                side, bound = 0, lo
            else:
                continue
            for k, value in enumerate(self._kinds[i][side]):
                if abs(value - bound) <= tol:
                    hits[k].append(i)
        names = [f"{kind}[{i}]" for kind, idx in zip(BOX_KINDS, hits, strict=True) for i in idx]
        names += [n for n, s in zip(self._names, self._slack, strict=True) if abs(s) <= tol]
        return tuple(names)

    def _fault(self, state: FilterState, reason: str, t0: int) -> FilterResult:
        self._faults += 1
        command = self.fail_safe(state)
        return FilterResult(
            command, FilterStatus.FAULT, (), (perf_counter_ns() - t0) * 1e-3, reason
        )


class _SolverFault(RobotError):
    """Internal: the QP solver did not deliver a usable answer."""


def _checked(value: np.ndarray, name: str, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape:
        raise ShapeError(f"{name}: expected shape {shape}, got {arr.shape}")
    return arr
