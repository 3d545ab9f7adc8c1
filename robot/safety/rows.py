"""Building the safety filter's QP: box bounds per joint, barrier rows, the qpsolvers problem.

This module only *builds* rows; :mod:`robot.safety.solver` solves them and
:mod:`robot.safety.filter` puts both together. Keeping the two apart (as mink's ``build_ik`` and
``solve_ik``) lets tests inspect the exact problem without a solver.

The box intersects four kinds per joint (:data:`BOX_KINDS`): velocity ``|a| <= v_max``,
acceleration ``|a - a_prev| <= a_max dt``, position ``q + dt a`` within the margined limits, and
braking: the stopping position ``q + dt a + a|a| / (2 A)`` within them too, which solved for ``a``
reads ``a <= A (-dt + sqrt(dt^2 + 2 max(d, 0) / A))`` (``d`` the distance to the upper limit,
mirrored for the lower). The barrier rows ``-dt J_k a <= gamma (h_k - table_margin)`` keep each
guarded point ``k`` above the table.
"""

from __future__ import annotations

import math
from operator import mul

import numpy as np
import qpsolvers

from robot.errors import RobotError, ShapeError
from robot.limits import N_JOINTS, JointLimits
from robot.safety.config import FilterConfig
from robot.state import FilterState

BOX_KINDS = ("velocity", "acceleration", "position", "braking")
"""Order of the box kinds in :meth:`SafetyFilter.bounds`."""


def checked(value: np.ndarray, name: str, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float array of ``shape``, or :class:`ShapeError` naming the argument."""
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape:
        raise ShapeError(f"{name}: expected shape {shape}, got {arr.shape}")
    return arr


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
        self.names = tuple(f"workspace[{p}]" for p in cfg.guarded_points)
        self.a_dt = (lim.a_max * cfg.dt).tolist()  # [rad/s] velocity change allowed per step
        # Per joint: margined limits [rad], v_max [rad/s], a_max dt [rad/s], 2 a_max [rad/s^2].
        consts = (q_hi, q_lo, lim.v_max, lim.a_max * cfg.dt, 2.0 * lim.a_max)
        self._joints = list(zip(*(c.tolist() for c in consts), strict=True))
        self.lb, self.ub = [0.0] * n, [0.0] * n
        self.kinds: list[tuple[tuple[float, ...], tuple[float, ...]]] = [((), ())] * n
        self.slack = [0.0] * m

    def check_state(
        self, state: FilterState
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The state's arrays as floats of the right shapes.

        Raises:
            ShapeError: Naming the field whose shape is wrong.
        """
        return (
            checked(state.q, "FilterState.q", (N_JOINTS,)),
            checked(state.a_prev, "FilterState.a_prev", (N_JOINTS,)),
            checked(state.heights, "FilterState.heights", (self.m,)),
            checked(state.jac_z, "FilterState.jac_z", (self.m, N_JOINTS)),
        )

    def box(self, qs: list[float], ps: list[float]) -> tuple[list[float], list[float], int]:
        """Bounds of every kind on every joint, kept in ``kinds``.

        The braking bound ``A (-dt + sqrt(dt^2 + 2 d / A))`` is evaluated as
        ``2 A d / (A dt + sqrt((A dt)^2 + 2 A d))``, which does not cancel for small ``d``.

        Args:
            qs: Joint positions [rad].
            ps: Previous command [rad/s].

        Returns:
            The tightest ``(lb, ub)`` [rad/s] and the first joint with ``lb > ub`` (-1 if none).
        """
        lb, ub, kinds, inv_dt, empty = self.lb, self.ub, self.kinds, 1.0 / self.config.dt, -1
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

    def barrier_rhs(self, hs: list[float]) -> list[float]:
        """Right-hand sides ``gamma (h_k - table_margin)`` [m] of the barrier rows."""
        gain, margin = self.config.barrier_gain, self.config.table_margin
        return [gain * (h - margin) for h in hs]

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
        self.box(q.tolist(), a_prev.tolist())
        lower, upper = zip(*self.kinds, strict=True)
        return np.array(lower).T, np.array(upper).T

    def problem(self, state: FilterState, command: np.ndarray) -> qpsolvers.Problem:
        """The QP in qpsolvers form; see :func:`build_problem`."""
        _, _, heights, jac_z = self.check_state(state)
        cmd = checked(command, "command", (N_JOINTS,))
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


def build_problem(
    state: FilterState,
    command: np.ndarray,
    limits: JointLimits | None = None,
    config: FilterConfig | None = None,
) -> qpsolvers.Problem:
    """The filter's QP in qpsolvers form, for inspection and cross-checks.

    The cost is ``0.5 a^T P a + q^T a`` with ``P = I`` and ``q = -command``, which is
    ``0.5 ||a - command||^2`` up to a constant. ``lb`` and ``ub`` are the tightest box kinds;
    ``G a <= h`` are the barrier rows, ``G = -dt J`` and ``h = gamma (heights - table_margin)``.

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
