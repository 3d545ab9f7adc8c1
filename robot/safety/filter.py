"""Safety filter: the closest joint-velocity command that keeps every hard limit.

Every control step solves the quadratic program

    min_a ||a - a_cmd||^2
    s.t.  lb <= a <= ub                            (velocity, acceleration, position, braking)
          -dt J_k a <= gamma (h_k - table_margin)  (one barrier row per guarded point k)

built by :mod:`robot.safety.rows` and solved by :mod:`robot.safety.solver`. The braking bound
keeps the *stopping* position inside the margined limits. It is what makes the fail-safe safe: if
the previous command ``a`` met it and was tracked exactly, the arm is at ``q' = q + dt a`` and
decelerating to ``a' = a - A dt`` gives ``q' + dt a' + a'^2 / (2A) = q + dt a + a^2 / (2A) -
A dt^2 / 2``, still inside; below ``A dt`` the fail-safe stops (``a' = 0``) at ``q' <= q_max``.
So along a filtered trajectory the box is never empty and repeated fail-safes come to rest inside
the limits.

The barrier rows stay feasible by the same kind of argument when ``gamma v_max <= A dt`` on every
joint: a guarded point that met its row at the previous step and moves as linearized can always
meet it again by slowing the whole previous command by the fraction ``gamma``, a change the
acceleration box allows. For Franka's limits this needs gamma <= 0.069 (joint 2), so the default
is 0.05 and a larger gain is refused at construction. With gamma = 0.2 a full-speed descent
towards the table needed more slowing than the box allows, the QP was infeasible, and the
fail-safe's joint-space braking let the point sink 1.3 cm below the table top.

With an identity Hessian the box-only optimum is ``clip(a_cmd, lb, ub)``; when that point also
meets the barrier rows it is the exact optimum of the full QP and OSQP is skipped. Otherwise the
persistent OSQP problem is updated and solved with polishing, and its answer is clipped into the
box and verified row by row. Anything unexpected fails closed to :meth:`SafetyFilter.fail_safe`.
"""

from __future__ import annotations

import math
from itertools import chain
from time import perf_counter_ns

import numpy as np
import qpsolvers

from robot.limits import N_JOINTS, JointLimits
from robot.safety.config import FilterConfig, FilterResult, FilterStatus
from robot.safety.rows import BOX_KINDS, SafetyRows, checked
from robot.safety.solver import PersistentOsqp, SolverFault
from robot.state import FilterState

_ACTIVE_TOL = 1e-9  # [rad/s] or [m]: distance under which a row counts as binding


class SafetyFilter:
    """Projects joint-velocity commands onto the safe set, failing closed.

    OSQP only runs when the box clip violates a barrier row. A filter keeps scratch state: do not
    share it between threads.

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
        self._faults = 0

    @property
    def faults(self) -> int:
        """Number of faults since construction or the last :meth:`reset`."""
        return self._faults

    def reset(self) -> None:
        """Zero the fault counter and the solver's warm start."""
        self._faults = 0
        self._qp.cold()

    def bounds(self, state: FilterState) -> tuple[np.ndarray, np.ndarray]:
        """Per-kind box bounds on the command.

        Returns:
            ``(lower, upper)``, each of shape (4, 7) [rad/s], rows in :data:`BOX_KINDS` order.
        """
        return self._rows.bounds(state)

    def build_problem(self, state: FilterState, command: np.ndarray) -> qpsolvers.Problem:
        """The filter's QP in qpsolvers form (see :func:`robot.safety.build_problem`)."""
        return self._rows.problem(state, command)

    def fail_safe(self, state: FilterState) -> np.ndarray:
        """Decelerate every joint toward rest at its acceleration limit, never past zero.

        Returns:
            ``sign(a_prev) * max(|a_prev| - a_max dt, 0)`` [rad/s]; 0 for joints whose previous
            command is not finite.
        """
        a_prev = checked(state.a_prev, "FilterState.a_prev", (N_JOINTS,))
        a = np.where(np.isfinite(a_prev), a_prev, 0.0)
        return np.sign(a) * np.maximum(np.abs(a) - np.array(self._rows.a_dt), 0.0)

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
        rows = self._rows
        q, a_prev, heights, jac_z = rows.check_state(state)
        cmd = checked(command, "command", (N_JOINTS,))
        cs, qs, ps = cmd.tolist(), q.tolist(), a_prev.tolist()
        hs, js = heights.tolist(), jac_z.tolist()
        if not all(map(math.isfinite, cs)):
            return self._fault(state, "non-finite command", t0)
        if not all(map(math.isfinite, chain(qs, ps, hs, *js))):
            fields = {"q": q, "a_prev": a_prev, "heights": heights, "jac_z": jac_z}
            bad = [name for name, arr in fields.items() if not np.isfinite(arr).all()]
            return self._fault(state, f"non-finite state: {', '.join(bad)}", t0)
        lb, ub, empty = rows.box(qs, ps)
        if empty >= 0:
            return self._fault(state, f"infeasible box: joint {empty}", t0)
        # With lb <= ub this clip meets every box row exactly; only the barrier rows can fail.
        xs = [hi if c > hi else lo if c < lo else c for c, lo, hi in zip(cs, lb, ub, strict=True)]
        rhs = rows.barrier_rhs(hs)  # barrier rows: -dt J a <= rhs  [m]
        if not (self.config.exact_shortcut and rows.barrier(xs, js, rhs) >= 0.0):
            try:
                xs = self._qp.solve(cmd, jac_z, lb, ub, rhs)
            except SolverFault as err:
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

    def _active(self, xs: list[float], cs: list[float]) -> tuple[str, ...]:
        """Names of the rows that hold the answer away from the command, box kinds first."""
        tol, rows = _ACTIVE_TOL, self._rows
        hits: list[list[int]] = [[] for _ in BOX_KINDS]
        for i, (x, c, lo, hi) in enumerate(zip(xs, cs, rows.lb, rows.ub, strict=True)):
            if c > x + tol and x >= hi - tol:
                side, bound = 1, hi
            elif c < x - tol and x <= lo + tol:
                side, bound = 0, lo
            else:
                continue
            for k, value in enumerate(rows.kinds[i][side]):
                if abs(value - bound) <= tol:
                    hits[k].append(i)
        names = [f"{kind}[{i}]" for kind, idx in zip(BOX_KINDS, hits, strict=True) for i in idx]
        names += [n for n, s in zip(rows.names, rows.slack, strict=True) if abs(s) <= tol]
        return tuple(names)

    def _fault(self, state: FilterState, reason: str, t0: int) -> FilterResult:
        self._faults += 1
        command = self.fail_safe(state)
        return FilterResult(
            command, FilterStatus.FAULT, (), (perf_counter_ns() - t0) * 1e-3, reason
        )
