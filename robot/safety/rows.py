"""Building the safety filter's QP: box bounds per joint, barrier rows, the qpsolvers problem.

This module only *builds* rows; :mod:`robot.safety.solver` solves them and
:mod:`robot.safety.filter` puts both together. Keeping the two apart (as mink's ``build_ik`` and
``solve_ik``) lets tests inspect the exact problem without a solver.

The box intersects four kinds per joint (:data:`BOX_KINDS`): velocity ``|a| <= v_max``,
acceleration ``|a - a_prev| <= a_max dt``, position ``q + dt a`` within the margined limits, and
braking: the stopping position ``q + dt a + a|a| / (2 A)`` within them too, which solved for ``a``
reads ``a <= A (-dt + sqrt(dt^2 + 2 max(d, 0) / A))`` (``d`` the distance to the upper limit,
mirrored for the lower). With a jerk limit (``limits.j_max``) a fifth kind bounds the change of
acceleration, ``|a - 2 a_prev + a_prev2| <= j_max dt^2``. The barrier rows
``-dt J_k a <= gamma (h_k - table_margin)`` keep each guarded point ``k`` above the table.

A previous command beyond ``v_max`` cannot have come from the filter: the rows read it clipped
to ``[-v_max, v_max]``. When the box of a joint is empty (the joint is beyond a margined limit by
more than its acceleration can make up in one step), :meth:`SafetyRows.recover` replaces it by
the command that brings the joint back inside as fast as the velocity and acceleration kinds
allow: those two are the arm's physics and always intersect, the position, braking and jerk
kinds give way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from operator import mul

import numpy as np
import qpsolvers

from robot.checks import real_array
from robot.errors import RobotError
from robot.limits import N_JOINTS, JointLimits
from robot.safety.config import FilterConfig
from robot.state import FilterState

BOX_KINDS = ("velocity", "acceleration", "position", "braking")
"""Order of the box kinds in :meth:`SafetyFilter.bounds` (then ``jerk`` with a jerk limit)."""

_ZEROS = np.zeros(N_JOINTS)
_ZEROS.setflags(write=False)
_NO_MOTION = (0.0,) * N_JOINTS
_F64 = np.dtype(np.float64)
_SHAPE = (N_JOINTS,)


class SafetyRows:
    """The filter's constraint rows for one arm (limits) and one set of settings (config).

    The per-step work on 7 joints is a few dozen float operations, so :meth:`box` runs on Python
    floats (a numpy call costs more than the arithmetic it would vectorize) and keeps its answer
    in the scratch attributes ``lb``, ``ub`` (tightest bounds), ``kinds`` (every kind per joint)
    and ``slack`` (barrier-row slacks of the last :meth:`barrier`): do not share between threads.

    Args:
        limits: Joint limits of the arm.
        config: Filter settings.

    Raises:
        RobotError: If the barrier gain exceeds what the acceleration limits can honour, or the
            position margin leaves no room between the limits.
    """

    def __init__(self, limits: JointLimits, config: FilterConfig) -> None:
        self.limits, self.config = lim, cfg = limits, config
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
        self.m = m
        self._h_shape, self._j_shape = (m,), (m, N_JOINTS)
        self.names = tuple(f"workspace[{p}]" for p in cfg.guarded_points)
        self.a_dt = (lim.a_max * cfg.dt).tolist()  # [rad/s] velocity change allowed per step
        # Per joint: margined limits [rad], +-v_max [rad/s], a_max dt [rad/s], 2 a_max [rad/s^2].
        consts = (q_hi, q_lo, lim.v_max, -lim.v_max, lim.a_max * cfg.dt, 2.0 * lim.a_max)
        self._joints = list(zip(*(c.tolist() for c in consts), strict=True))
        self._v_low = float(np.min(lim.v_max))  # below it no previous command needs clipping
        self.kind_names = BOX_KINDS if lim.j_max is None else (*BOX_KINDS, "jerk")
        self._j_dt2 = None if lim.j_max is None else (lim.j_max * cfg.dt**2).tolist()
        self.lb, self.ub = [0.0] * n, [0.0] * n
        self.kinds: list[tuple[tuple[float, ...], tuple[float, ...]]] = [((), ())] * n
        self.slack = [0.0] * m

    def check_state(
        self, state: FilterState, a_prev: Sequence[float] = _NO_MOTION
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The state's arrays as float64 of the right shapes.

        Args:
            state: The state as given.
            a_prev: Previous command to use when ``state.a_prev`` is None [rad/s].

        Raises:
            ShapeError: Naming the field whose shape or dtype is wrong.
        """
        if type(state) is not FilterState and not isinstance(state, FilterState):
            raise RobotError(f"state: expected a FilterState, got {type(state).__name__}")
        q, p, h, j = state.q, state.a_prev, state.heights, state.jac_z
        if (  # the hot path: float64 arrays of the right shapes, as Panda.filter_state makes
            type(q) is np.ndarray
            and type(p) is np.ndarray
            and type(h) is np.ndarray
            and type(j) is np.ndarray
            and q.dtype is _F64
            and p.dtype is _F64
            and h.dtype is _F64
            and j.dtype is _F64
            and q.shape == _SHAPE
            and p.shape == _SHAPE
            and h.shape == self._h_shape
            and j.shape == self._j_shape
        ):
            return q, p, h, j
        m = self.m
        return (
            real_array(state.q, "FilterState.q", (N_JOINTS,)),
            np.array(a_prev, dtype=float)
            if state.a_prev is None
            else real_array(state.a_prev, "FilterState.a_prev", (N_JOINTS,)),
            real_array(state.heights, "FilterState.heights", (m,)),
            real_array(state.jac_z, "FilterState.jac_z", (m, N_JOINTS)),
        )

    def check_prev2(self, state: FilterState, a_prev2: Sequence[float]) -> list[float]:
        """The command two steps back, as floats (only read with a jerk limit)."""
        if state.a_prev2 is None:
            return [float(v) for v in a_prev2]
        return real_array(state.a_prev2, "FilterState.a_prev2", (N_JOINTS,)).tolist()

    def box(
        self, qs: list[float], ps: list[float], p2s: list[float] | None = None
    ) -> tuple[list[float], list[float], int]:
        """Bounds of every kind on every joint, kept in ``kinds``.

        The braking bound ``A (-dt + sqrt(dt^2 + 2 d / A))`` is evaluated as
        ``2 A d / (A dt + sqrt((A dt)^2 + 2 A d))``, which does not cancel for small ``d``.

        Args:
            qs: Joint positions [rad].
            ps: Previous command [rad/s] (read clipped to the velocity limits).
            p2s: Command two steps back [rad/s], for the jerk kind (zeros when None).

        Returns:
            The tightest ``(lb, ub)`` [rad/s] and the first joint with ``lb > ub`` (-1 if none).
        """
        if self._j_dt2 is not None:
            return self._box_jerk(qs, ps, p2s)
        if max(ps) > self._v_low or min(ps) < -self._v_low:  # read a_prev within +-v_max
            ps = [
                v if p > v else nv if p < nv else p
                for p, (_, _, v, nv, _, _) in zip(ps, self._joints, strict=True)
            ]
        lb, ub, kinds, inv_dt, empty = self.lb, self.ub, self.kinds, 1.0 / self.config.dt, -1
        sqrt = math.sqrt
        for i, (q_hi, q_lo, v, nv, adt, two_a) in enumerate(self._joints):
            up, down, p = q_hi - qs[i], qs[i] - q_lo, ps[i]  # [rad] to the margined limits
            s_up = two_a * up if up > 0.0 else 0.0
            s_down = two_a * down if down > 0.0 else 0.0
            upper = (v, p + adt, up * inv_dt, s_up / (adt + sqrt(adt * adt + s_up)))
            lower = (nv, p - adt, -down * inv_dt, -s_down / (adt + sqrt(adt * adt + s_down)))
            kinds[i] = (lower, upper)
            lb[i], ub[i] = max(lower), min(upper)
            if lb[i] > ub[i] and empty < 0:
                empty = i
        return lb, ub, empty

    def _box_jerk(
        self, qs: list[float], ps: list[float], p2s: list[float] | None
    ) -> tuple[list[float], list[float], int]:
        """:meth:`box` with the jerk kind appended to every joint's bounds."""
        lb, ub, kinds, inv_dt, empty = self.lb, self.ub, self.kinds, 1.0 / self.config.dt, -1
        sqrt, jerk = math.sqrt, self._j_dt2 or []
        for i, (q_hi, q_lo, v, _, adt, two_a) in enumerate(self._joints):
            up, down = q_hi - qs[i], qs[i] - q_lo
            p = min(max(ps[i], -v), v)
            p2 = 0.0 if p2s is None else min(max(p2s[i], -v), v)
            s_up = two_a * up if up > 0.0 else 0.0
            s_down = two_a * down if down > 0.0 else 0.0
            upper = (
                v,
                p + adt,
                up * inv_dt,
                s_up / (adt + sqrt(adt * adt + s_up)),
                2.0 * p - p2 + jerk[i],
            )
            lower = (
                -v,
                p - adt,
                -down * inv_dt,
                -s_down / (adt + sqrt(adt * adt + s_down)),
                2.0 * p - p2 - jerk[i],
            )
            kinds[i] = (lower, upper)
            lb[i], ub[i] = max(lower), min(upper)
            if lb[i] > ub[i] and empty < 0:
                empty = i
        return lb, ub, empty

    def recover(self, qs: list[float]) -> list[int]:
        """Make every empty joint box non-empty; call after :meth:`box` found one.

        On such a joint the velocity and acceleration kinds (the hard interval) are kept and the
        other kinds are moved into it: the command goes back towards the limit it is beyond as
        fast as the hard interval allows (when the position and stopping-position kinds pull
        apart, the side the joint is beyond wins).

        Args:
            qs: Joint positions [rad], as given to :meth:`box`.

        Returns:
            The joints whose box was replaced.
        """
        lb, ub, recovered = self.lb, self.ub, []
        for i, (lower, upper) in enumerate(self.kinds):
            if lb[i] <= ub[i]:
                continue
            hard_lo, hard_hi = max(lower[:2]), min(upper[:2])
            soft_lo, soft_hi = max(lower[2:]), min(upper[2:])
            if soft_lo > soft_hi:  # beyond the upper limit: go down; beyond the lower: go up
                if qs[i] > self._joints[i][0]:
                    soft_lo = soft_hi
                else:
                    soft_hi = soft_lo
            lb[i] = min(max(soft_lo, hard_lo), hard_hi)
            ub[i] = max(min(soft_hi, hard_hi), hard_lo)
            recovered.append(i)
        return recovered

    def barrier_rhs(self, hs: list[float]) -> list[float]:
        """Right-hand sides of the barrier rows [m].

        ``gamma (h_k - table_margin)`` above the margin; below it ``h_k - table_margin``: a point
        under the margin is asked back above it within one step (the recovery QP makes it rise
        as fast as the box allows when that is too much), not only a fraction gamma of the way.
        """
        gain, margin = self.config.barrier_gain, self.config.table_margin
        return [gain * (h - margin) if h >= margin else h - margin for h in hs]

    def barrier(self, xs: list[float], js: list[list[float]], rhs: list[float]) -> float:
        """Fill ``slack`` with ``dt J_k x + rhs_k`` [m] and return the smallest (inf if none)."""
        dt, slack = self.config.dt, self.slack
        for k in range(self.m):
            slack[k] = dt * sum(map(mul, js[k], xs)) + rhs[k]
        return min(slack, default=math.inf)

    def bounds(self, state: FilterState) -> tuple[np.ndarray, np.ndarray]:
        """Per-kind box bounds on the command.

        Returns:
            ``(lower, upper)``, each of shape (4, 7) [rad/s], rows in :data:`BOX_KINDS` order.
        """
        q, a_prev, _, _ = self.check_state(state)
        self.box(q.tolist(), a_prev.tolist(), self.check_prev2(state, _NO_MOTION))
        lower, upper = zip(*self.kinds, strict=True)
        return np.array(lower).T, np.array(upper).T

    def problem(self, state: FilterState, command: np.ndarray) -> qpsolvers.Problem:
        """The QP in qpsolvers form; see :func:`build_problem`."""
        q, a_prev, heights, jac_z = self.check_state(state)
        cmd = real_array(command, "command", (N_JOINTS,))
        qs = q.tolist()
        _, _, empty = self.box(qs, a_prev.tolist(), self.check_prev2(state, _NO_MOTION))
        if empty >= 0:
            self.recover(qs)
        cfg = self.config
        return qpsolvers.Problem(
            P=np.eye(N_JOINTS),
            q=-cmd,
            G=-cfg.dt * jac_z,
            h=np.array(self.barrier_rhs(heights.tolist())),
            lb=np.array(self.lb),
            ub=np.array(self.ub),
        )


def build_problem(
    state: FilterState,
    command: np.ndarray,
    limits: JointLimits | None = None,
    config: FilterConfig | None = None,
) -> qpsolvers.Problem:
    """The filter's QP in qpsolvers form, for inspection and cross-checks.

    The cost is ``0.5 a^T P a + q^T a`` with ``P = I`` and ``q = -command``, which is
    ``0.5 ||a - command||^2`` up to a constant. ``lb`` and ``ub`` are the tightest box kinds
    (the recovery box on a joint whose box is empty, see :meth:`SafetyRows.recover`);
    ``G a <= h`` are the barrier rows, ``G = -dt J`` and ``h = gamma (heights - table_margin)``
    (``heights - table_margin`` below the margin, see :meth:`SafetyRows.barrier_rhs`).

    Args:
        state: The arm's state.
        command: Requested joint velocity, shape (7,) [rad/s].
        limits: Joint limits; Franka's unscaled limits when None.
        config: Filter settings; the defaults when None.
    """
    rows = SafetyRows(
        limits if limits is not None else JointLimits.franka(),
        config if config is not None else FilterConfig(),
    )
    return rows.problem(state, command)


def violation(
    limits: JointLimits, config: FilterConfig, state: FilterState, a: np.ndarray
) -> float:
    """Largest violation of any constraint row by the command ``a``, from the physical forms.

    Box rows are in [rad/s] (velocity, acceleration, jerk) or [rad] (position, stopping
    position); workspace rows in [m]. Non-finite input counts as an infinite violation. The
    previous command is read clipped to the velocity limits, as the filter reads it (zeros when
    ``state.a_prev`` is None).

    Returns:
        0.0 when ``a`` is feasible, else the largest violation.
    """
    a, q = np.asarray(a, dtype=float), np.asarray(state.q, dtype=float)
    if not np.all(np.isfinite(a)):
        return float("inf")
    v_max = limits.v_max
    a_prev = _ZEROS if state.a_prev is None else np.asarray(state.a_prev, dtype=float)
    a_prev = np.clip(a_prev, -v_max, v_max)
    dt, margin = config.dt, config.position_margin
    lo, hi = limits.q_min + margin, limits.q_max - margin
    q_next = q + dt * a
    q_stop = q_next + a * np.abs(a) / (2.0 * limits.a_max)
    h = np.asarray(state.heights, dtype=float)
    h_next = h + dt * (np.asarray(state.jac_z, dtype=float) @ a)
    above = np.maximum(h - config.table_margin, 0.0)
    floor = config.table_margin + (1.0 - config.barrier_gain) * above
    rows = [
        np.abs(a) - v_max,
        np.abs(a - a_prev) - limits.a_max * dt,
        q_next - hi,
        lo - q_next,
        q_stop - hi,
        lo - q_stop,
        floor - h_next,
    ]
    if limits.j_max is not None:
        a_prev2 = _ZEROS if state.a_prev2 is None else np.asarray(state.a_prev2, dtype=float)
        a_prev2 = np.clip(a_prev2, -v_max, v_max)
        rows.append(np.abs(a - 2.0 * a_prev + a_prev2) - limits.j_max * dt * dt)
    worst = float(np.max(np.concatenate(rows), initial=0.0))
    return worst if np.isfinite(worst) else float("inf")
