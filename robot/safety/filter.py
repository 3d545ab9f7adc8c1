"""Safety filter: the closest joint-velocity command that keeps every hard limit.

Every control step solves the quadratic program

    min_a ||a - a_cmd||^2
    s.t.  lb <= a <= ub                            (velocity, acceleration, position, braking)
          -dt J_k a <= gamma (h_k - table_margin)  (one barrier row per guarded point k)

built by :mod:`robot.safety.rows` and solved by :mod:`robot.safety.solver`. The braking bound
keeps the *stopping* position inside the margined limits. It is what keeps the box non-empty: if
the previous command ``a`` met it and was tracked exactly, the arm is at ``q' = q + dt a`` and
decelerating to ``a' = a - A dt`` gives ``q' + dt a' + a'^2 / (2A) = q + dt a + a^2 / (2A) -
A dt^2 / 2``, still inside; below ``A dt`` the box holds ``a' = 0`` at ``q' <= q_max``. So along
a filtered trajectory the box is never empty and repeated braking comes to rest inside the
limits.

The barrier rows stay feasible by the same kind of argument when ``gamma v_max <= A dt`` on every
joint: a guarded point that met its row at the previous step and moves as linearized can always
meet it again by slowing the whole previous command by the fraction ``gamma``, a change the
acceleration box allows. For Franka's limits this needs gamma <= 0.069 (joint 2), so the default
is 0.05 and a larger gain is refused at construction. With gamma = 0.2 a full-speed descent
towards the table needed more slowing than the box allows, the QP was infeasible, and the
old fail-safe's joint-space braking let the point sink 1.3 cm below the table top.

With an identity Hessian the box-only optimum is ``clip(a_cmd, lb, ub)``; when that point also
meets the barrier rows it is the exact optimum of the full QP and OSQP is skipped. Otherwise the
persistent OSQP problem is updated and solved with polishing, and its answer is clipped into the
box and verified row by row.

Fail-safe, in this order: a solver answer that is not verified (status, NaN, a
residual above tolerance) is retried on a fresh OSQP problem ("cold"), then with DAQP
(:mod:`robot.safety.dense`). A joint beyond a margined limit gets the box of
:meth:`SafetyRows.recover <robot.safety.rows.SafetyRows.recover>`, and table rows that no command
in the box can meet get :func:`~robot.safety.dense.recovery_qp`: both bring the state back as
fast as the limits allow and are reported as CLAMPED with ``recovery[...]`` rows. Only a
non-finite input, or every solver failing, is a FAULT: its command brakes the previous one by a
common factor (:mod:`robot.safety.fallback`) projected onto every row (table rows included),
never above ``v_max`` whatever ``a_prev`` says.

The filter owns its previous output: a state with ``a_prev=None`` is filtered against it (a
recording can still be replayed by passing ``a_prev``). Every solve starts from the same solver
state, so the same state and command give the same result whatever came before.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from itertools import chain
from time import perf_counter_ns

import numpy as np
import qpsolvers

from robot.checks import real_array
from robot.command import ArmSpec, SafeCommand
from robot.errors import RobotError
from robot.limits import N_JOINTS, JointLimits
from robot.safety.config import FilterConfig, FilterResult, FilterStatus
from robot.safety.dense import daqp_qp, recovery_qp
from robot.safety.fallback import clipped_previous, common_brake
from robot.safety.rows import SafetyRows
from robot.safety.solver import PersistentOsqp, SolverFault
from robot.state import FilterState

_ACTIVE_TOL = 1e-9  # [rad/s] or [m]: distance under which a row counts as binding
_OSQP_LONGEST = 1e4  # [rad/s]: longer commands go straight to DAQP (ADMM stalls on them)
_PASS, _CLAMPED = FilterStatus.PASS, FilterStatus.CLAMPED
_F64, _SHAPE = np.dtype(np.float64), (N_JOINTS,)
_NONE: list[int] = []  # shared and never mutated: "no joint", "no row"


class SafetyFilter:
    """Projects joint-velocity commands onto the safe set, failing closed.

    OSQP only runs when the box clip violates a barrier row. A filter keeps scratch state and its
    previous output: do not share it between threads or arms.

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
            RobotError: If the barrier gain exceeds what the acceleration limits allow, or the
                position margin leaves no room between the limits.
        """
        self.limits = limits if limits is not None else JointLimits.franka()
        self.config = cfg = config if config is not None else FilterConfig()
        self._rows = SafetyRows(self.limits, cfg)
        self._qp = PersistentOsqp(self._rows.m, cfg.dt, cfg.eps)
        self._v_max = self.limits.v_max.tolist()
        self._dt, self._shortcut = cfg.dt, cfg.exact_shortcut
        self._gain, self._margin = cfg.barrier_gain, cfg.table_margin
        self._jerk = self.limits.j_max is not None
        self._last: tuple[float, ...] = (0.0,) * N_JOINTS  # own outputs, immutable
        self._last2: tuple[float, ...] = (0.0,) * N_JOINTS
        self._faults = self._retries = self._recoveries = 0

    def check_arm(self, arm: ArmSpec) -> None:
        """Raise :class:`RobotError` unless this filter was built for ``arm``'s dt and limits."""
        if abs(arm.dt - self.config.dt) > 1e-12:
            raise RobotError(
                f"SafetyFilter: built for dt={self.config.dt} s, the arm runs at dt={arm.dt} s"
            )
        if not self.limits.matches(arm.limits):
            raise RobotError("SafetyFilter: built for other joint limits than the arm's")

    @property
    def faults(self) -> int:
        """Number of faults since construction or the last :meth:`reset`."""
        return self._faults

    @property
    def retries(self) -> int:
        """Calls the persistent OSQP did not answer and a retry (fresh OSQP, DAQP) did."""
        return self._retries

    @property
    def recoveries(self) -> int:
        """Calls that brought a state beyond a margined limit or the table margin back."""
        return self._recoveries

    @property
    def previous(self) -> np.ndarray:
        """The filter's last output [rad/s] (zeros after construction and :meth:`reset`)."""
        return np.array(self._last)

    def reset(self) -> None:
        """Zero the counters, the previous output and the solver's warm start."""
        self._faults = self._retries = self._recoveries = 0
        self._last = self._last2 = (0.0,) * N_JOINTS
        self._qp.cold()

    def bounds(self, state: FilterState) -> tuple[np.ndarray, np.ndarray]:
        """Per-kind box bounds on the command.

        Returns:
            ``(lower, upper)``, each of shape (k, 7) [rad/s], rows in :data:`BOX_KINDS` order
            (then ``jerk`` with a jerk limit).
        """
        return self._rows.bounds(self._resolved(state))

    def build_problem(self, state: FilterState, command: np.ndarray) -> qpsolvers.Problem:
        """The filter's QP in qpsolvers form (see :func:`robot.safety.build_problem`)."""
        return self._rows.problem(self._resolved(state), command)

    def fail_safe(self, state: FilterState) -> np.ndarray:
        """The command of a fault: brake the previous command, keeping every row it can.

        Returns:
            The common-factor brake of the previous command (clipped to ``v_max``, non-finite
            entries replaced by the filter's own previous output) projected onto the rows when
            the state is finite [rad/s].
        """
        q, a_prev, heights, jac_z = self._rows.check_state(state, self._last)
        return np.array(self._brake(q, a_prev, heights, jac_z, self._prev2(state)))

    def filter(self, state: FilterState, command: np.ndarray) -> FilterResult:
        """Return the safe command closest to ``command``.

        Args:
            state: The arm's current state.
            command: Requested joint velocity, shape (7,) [rad/s].

        Returns:
            The filtered command and its status; on a fault, the fail-safe command.

        Raises:
            ShapeError: If an array has the wrong shape or is not real numbers (a programming
                error, not a fault).
        """
        t0 = perf_counter_ns()
        rows = self._rows
        q, a_prev, heights, jac_z = rows.check_state(state, self._last)
        if type(command) is np.ndarray and command.dtype is _F64 and command.shape == _SHAPE:
            cmd = command
        else:
            cmd = real_array(command, "command", _SHAPE)
        cs, qs, ps = cmd.tolist(), q.tolist(), a_prev.tolist()
        hs, js = heights.tolist(), jac_z.tolist()
        p2s = self._prev2(state) if self._jerk else None
        if not all(map(math.isfinite, cs)):
            return self._fault(state, "non-finite command", t0)
        if not all(map(math.isfinite, chain(qs, ps, hs, *js))):
            fields = {"q": q, "a_prev": a_prev, "heights": heights, "jac_z": jac_z}
            bad = [name for name, arr in fields.items() if not np.isfinite(arr).all()]
            return self._fault(state, f"non-finite state: {', '.join(bad)}", t0)
        lb, ub, empty = rows.box(qs, ps, p2s)
        recovered = rows.recover(qs) if empty >= 0 else _NONE
        # With lb <= ub this clip meets every box row exactly; only the barrier rows can fail.
        xs = [hi if c > hi else lo if c < lo else c for c, lo, hi in zip(cs, lb, ub, strict=True)]
        gain, margin = self._gain, self._margin  # barrier rows -dt J a <= rhs [m], as barrier_rhs
        rhs = [gain * (h - margin) if h >= margin else h - margin for h in hs]
        sunk: list[int] = _NONE
        if not (self._shortcut and rows.barrier(xs, js, rhs) >= 0.0):
            try:
                xs, sunk = self._solve(cmd, jac_z, js, rhs)
            except SolverFault as err:
                return self._fault(state, str(err), t0)
        x = np.array(xs)
        velocity = tuple(xs)
        self._last2, self._last = self._last, velocity
        safe = SafeCommand(velocity, self._dt, self.limits)
        if xs == cs and not recovered:
            return FilterResult(x, _PASS, (), (perf_counter_ns() - t0) * 1e-3, None, safe)
        active = self._active(xs, cs, recovered, sunk)
        if recovered or sunk:
            self._recoveries += 1
        return FilterResult(x, _CLAMPED, active, (perf_counter_ns() - t0) * 1e-3, None, safe)

    __call__ = filter

    # ------------------------------------------------------------------ solving
    def _solve(
        self, cmd: np.ndarray, jac_z: np.ndarray, js: list[list[float]], rhs: list[float]
    ) -> tuple[list[float], list[int]]:
        """The verified optimum: persistent OSQP, then a fresh OSQP, then DAQP, then recovery.

        Returns:
            The command and the barrier rows left violated by a recovery (empty otherwise).

        Raises:
            SolverFault: When no solver delivers a verified answer.
        """
        rows, dt = self._rows, self.config.dt
        lb, ub = rows.lb, rows.ub
        reasons: list[str] = []
        attempts: tuple[Callable[..., list[float]] | None, ...] = (
            self._qp.solve,
            self._qp.fresh,
            None,
        )
        if max(map(abs, cmd.tolist())) > _OSQP_LONGEST:
            attempts = (None,)
        for k, attempt in enumerate(attempts):
            try:
                if attempt is None:
                    xs = daqp_qp(cmd, jac_z, dt, lb, ub, rhs)
                else:
                    xs = attempt(cmd, jac_z, lb, ub, rhs)
            except SolverFault as err:
                reasons.append(str(err))
                continue
            worst, row = self._worst_row(xs, js, rhs)
            if worst >= -self.config.tolerance:
                self._retries += k > 0
                return xs, []
            reasons.append(f"residual {-worst:.1e} on {self._row_name(row)}")
        try:
            xs, excess = recovery_qp(cmd, jac_z, dt, lb, ub, rhs)
        except SolverFault as err:
            raise SolverFault("; ".join([*reasons, str(err)])) from err
        worst, row = self._worst_row(xs, js, [r + e for r, e in zip(rhs, excess, strict=True)])
        if not worst >= -self.config.tolerance:
            reasons.append(f"recovery residual {-worst:.1e} on {self._row_name(row)}")
            raise SolverFault("; ".join(reasons))
        return xs, [k for k, e in enumerate(excess) if e > self.config.tolerance]

    def _worst_row(
        self, xs: list[float], js: list[list[float]], rhs: list[float]
    ) -> tuple[float, int]:
        """Smallest slack over every row at ``xs`` and the row's index (NaN beats everything).

        Rows 0-6 are the joint boxes (``min(x - lb, ub - x)`` [rad/s]), then the barrier rows.
        """
        worst, row = math.inf, -1
        for i, (x, lo, hi) in enumerate(zip(xs, self._rows.lb, self._rows.ub, strict=True)):
            s = min(x - lo, hi - x)
            if not s >= worst:
                worst, row = s, i
                if s != s:
                    return s, i
        self._rows.barrier(xs, js, rhs)
        for k, s in enumerate(self._rows.slack):
            if not s >= worst:
                worst, row = s, N_JOINTS + k
                if s != s:
                    return s, row
        return worst, row

    def _row_name(self, row: int) -> str:
        return f"box[{row}]" if row < N_JOINTS else self._rows.names[row - N_JOINTS]

    def _active(
        self, xs: list[float], cs: list[float], recovered: list[int], sunk: list[int]
    ) -> tuple[str, ...]:
        """Names of the rows that hold the answer away from the command, box kinds first."""
        tol, rows = _ACTIVE_TOL, self._rows
        hits: list[list[int]] = [[] for _ in rows.kind_names]
        for i, (x, c, lo, hi) in enumerate(zip(xs, cs, rows.lb, rows.ub, strict=True)):
            if c > x + tol and x >= hi - tol:
                side, bound = 1, hi
            elif c < x - tol and x <= lo + tol:
                side, bound = 0, lo
            else:
                continue
            if recovered and i in recovered:
                continue
            for k, value in enumerate(rows.kinds[i][side]):
                if abs(value - bound) <= tol:
                    hits[k].append(i)
        names = [
            f"{kind}[{i}]" for kind, idx in zip(rows.kind_names, hits, strict=True) for i in idx
        ]
        if recovered:
            names += [f"recovery[{i}]" for i in recovered]
        names += [n for n, s in zip(rows.names, rows.slack, strict=True) if abs(s) <= tol]
        if sunk:
            names += [f"recovery[{rows.names[k]}]" for k in sunk]
        return tuple(names)

    # ------------------------------------------------------------------ answers
    def _prev2(self, state: FilterState) -> list[float] | None:
        return self._rows.check_prev2(state, self._last2) if self._jerk else None

    def _resolved(self, state: FilterState) -> FilterState:
        return state if state.a_prev is not None else replace(state, a_prev=np.array(self._last))

    def _answer(
        self,
        x: np.ndarray,
        status: FilterStatus,
        active: tuple[str, ...],
        t0: int,
        fault: str | None = None,
    ) -> FilterResult:
        velocity = tuple(x.tolist())
        self._last2, self._last = self._last, velocity
        safe = SafeCommand(velocity, self._dt, self.limits)
        return FilterResult(x, status, active, (perf_counter_ns() - t0) * 1e-3, fault, safe)

    def _brake(
        self,
        q: np.ndarray,
        a_prev: np.ndarray,
        heights: np.ndarray,
        jac_z: np.ndarray,
        p2s: list[float] | None,
    ) -> list[float]:
        """The fault command (see :meth:`fail_safe`)."""
        rows = self._rows
        base = clipped_previous(a_prev.tolist(), list(self._last), self._v_max)
        target = common_brake(base, rows.a_dt)
        qs, hs, js = q.tolist(), heights.tolist(), jac_z.tolist()
        if not all(map(math.isfinite, chain(qs, hs, *js))):
            return target
        lb, ub, empty = rows.box(qs, base, p2s)
        if empty >= 0:
            rows.recover(qs)
        xs = [min(max(t, lo), hi) for t, lo, hi in zip(target, lb, ub, strict=True)]
        rhs = rows.barrier_rhs(hs)
        if rows.barrier(xs, js, rhs) >= 0.0:
            return xs
        try:
            return self._solve(np.array(target), jac_z, js, rhs)[0]
        except SolverFault:
            return target

    def _fault(self, state: FilterState, reason: str, t0: int) -> FilterResult:
        self._faults += 1
        command = self.fail_safe(state)
        return self._answer(command, FilterStatus.FAULT, (), t0, reason)
