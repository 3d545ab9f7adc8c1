"""The second solver: DAQP on the dense QP, and the recovery QP for unreachable table rows.

DAQP (a dual active-set method) solves the filter's 7-variable problem exactly: the rows it
holds active are met as equalities, the others are checked with a primal tolerance of 1e-12.
It answers where OSQP's first-order iterations stall (commands of 1e2-1e8 rad/s, as the
safety fuzz found).

Commands are rescaled first: ``min 0.5 ||a||^2 - c . a`` has the same minimizer as
``min 0.5 ||a||^2 / s - (c / s) . a`` for ``s > 0``, so ``s = max(1, |c|_inf)`` keeps the
numbers near one. Commands longer than 1e10 rad/s are first shortened to that length along
their direction, which moves the answer (the feasible set's extreme point in that direction) by
less than one part in 1e10 of the velocity limit.

When the table rows cannot all be met under the box (a guarded point below the margin, or
moving down faster than the acceleration limits can stop), :func:`recovery_qp` first finds the
smallest violation of those rows, squared and summed, that the box allows (the point rises as
fast as it can), then the command closest to the request among those that violate the rows by
no more than that.
"""

from __future__ import annotations

from ctypes import c_int

import daqp
import numpy as np

from robot.limits import N_JOINTS
from robot.safety.solver import SolverFault

_INF = 1e30
_LONGEST = 1e10  # [rad/s] commands are shortened to this length
_PRIMAL_TOL = 1e-12
_EPS_COST = 1e-8  # weight of ||a||^2 against the squared slack in the recovery's first stage


def _solve(
    h: np.ndarray, f: np.ndarray, a: np.ndarray, upper: np.ndarray, lower: np.ndarray
) -> np.ndarray:
    sense = np.zeros(upper.size, dtype=c_int)
    try:
        x, _, flag, _ = daqp.solve(
            h, f, a, upper, lower, sense, primal_tol=_PRIMAL_TOL, iter_limit=1000
        )
    except Exception as err:  # whatever goes wrong inside the solver must fail closed
        raise SolverFault(f"daqp error: {type(err).__name__}: {err}") from err
    if flag != 1:
        raise SolverFault(f"daqp exit flag {flag}" + (" (infeasible)" if flag == -1 else ""))
    x = np.asarray(x, dtype=float)
    if x.shape != (f.size,) or not np.all(np.isfinite(x)):
        raise SolverFault("daqp returned a malformed answer")
    return x


def _scaled(cmd: np.ndarray) -> tuple[float, np.ndarray]:
    """The cost scale ``1 / s`` and the linear term ``-c / s`` (c shortened when too long)."""
    longest = float(np.max(np.abs(cmd), initial=0.0))
    c = cmd * (_LONGEST / longest) if longest > _LONGEST else cmd
    s = max(1.0, min(longest, _LONGEST))
    return 1.0 / s, -c / s


def daqp_qp(
    cmd: np.ndarray,
    jac_z: np.ndarray,
    dt: float,
    lb: list[float],
    ub: list[float],
    rhs: list[float],
) -> list[float]:
    """Solve the filter's QP with DAQP; return ``x`` clipped into the box.

    Args:
        cmd: Requested joint velocity (7,) [rad/s], finite.
        jac_z: z-rows of the guarded points' Jacobians (m, 7) [m/rad].
        dt: Control period [s].
        lb: Lower box bounds [rad/s].
        ub: Upper box bounds [rad/s].
        rhs: Right-hand sides of the barrier rows [m].

    Raises:
        SolverFault: When DAQP reports anything but an optimum (``(infeasible)`` named).
    """
    weight, f = _scaled(cmd)
    x = _solve(
        np.eye(N_JOINTS) * weight,
        f,
        -dt * jac_z,
        np.array([*ub, *rhs]),
        np.array([*lb, *([-_INF] * len(rhs))]),
    )
    return [min(max(v, lo), hi) for v, lo, hi in zip(x.tolist(), lb, ub, strict=True)]


def recovery_qp(
    cmd: np.ndarray,
    jac_z: np.ndarray,
    dt: float,
    lb: list[float],
    ub: list[float],
    rhs: list[float],
) -> tuple[list[float], list[float]]:
    """The command for table rows that cannot all be met: least violation, then closest.

    Arguments as :func:`daqp_qp`.

    Returns:
        The command (7,) [rad/s], inside the box, and the violation it leaves on each barrier
        row [m] (0 where the row is met).

    Raises:
        SolverFault: When DAQP fails on the first stage.
    """
    n, m = N_JOINTS, len(rhs)
    g = -dt * jac_z
    # Stage 1 in (a, s): min 0.5 sum s^2 + 0.5 eps ||a||^2, box on a, s >= 0, G a - s <= rhs.
    h = np.diag([_EPS_COST] * n + [1.0] * m)
    a_rows = np.hstack([g, -np.eye(m)])
    first = _solve(
        h,
        np.zeros(n + m),
        a_rows,
        np.array([*ub, *([_INF] * m), *rhs]),
        np.array([*lb, *([0.0] * m), *([-_INF] * m)]),
    )
    a = [min(max(v, lo), hi) for v, lo, hi in zip(first[:n].tolist(), lb, ub, strict=True)]
    excess = np.maximum(g @ np.array(a) - np.array(rhs), 0.0)
    # Stage 2: the closest command that violates each row by no more than stage 1 did.
    relaxed = (np.array(rhs) + excess + _PRIMAL_TOL).tolist()
    try:
        a = daqp_qp(cmd, jac_z, dt, lb, ub, relaxed)
    except SolverFault:
        pass  # stage 1's answer is the recovery command
    excess = np.maximum(g @ np.array(a) - np.array(rhs), 0.0)
    return a, excess.tolist()
