"""Solving the safety filter's QP with one persistent OSQP problem (set up once, then updated).

The problem is ``min 0.5 ||a||^2 - command . a`` s.t. ``lb <= a <= ub`` and
``-dt J a <= rhs``: ``P = I``, ``A = [I; -dt J]`` with a fully dense ``J`` block, so that only the
vectors and ``A``'s data change from step to step. OSQP defaults do not give hard limits, so the
problem is solved with polishing and the caller verifies the answer row by row.

Determinism: every solve starts from the same solver state whatever came before: a zero warm
start and OSQP's initial step size ``rho`` (which its adaptive rule changes during a solve and
would otherwise carry into the next one). OSQP's own (Ruiz) scaling is off, because it keeps
state from one data update to the next (the same problem gave answers up to 2e-14 rad/s apart
after different histories); each barrier row is scaled to unit norm here instead, a function of
the current data only. So the same problem gives the same answer, bit for bit, at any point of a
run. :meth:`PersistentOsqp.fresh` is the retry that shares nothing with the persistent problem:
a new OSQP setup used once.
"""

from __future__ import annotations

import contextlib
import io
from typing import Any

import numpy as np
import osqp
import scipy.sparse as sp

from robot.errors import RobotError
from robot.limits import N_JOINTS

_OSQP_INF = 1e30  # OSQP's infinity
_POLISH_NO_ACTIVE_SET = 2  # OSQP_POLISH_NO_ACTIVE_SET_FOUND (C API; not exported to Python)


class SolverFault(RobotError):
    """The QP solver did not deliver a usable answer (the filter then tries the next one)."""


class _Discard(io.TextIOBase):
    """A text sink that drops everything written to it."""

    def write(self, s: str) -> int:
        return len(s)


class PersistentOsqp:
    """The filter's QP as one OSQP problem that is updated and re-solved every call.

    Args:
        m: Number of barrier rows (guarded points).
        dt: Control period [s].
        eps: OSQP absolute and relative tolerance.

    Attributes:
        osqp: The OSQP solver object (tests may replace it with a stand-in).
    """

    def __init__(self, m: int, dt: float, eps: float) -> None:
        n = N_JOINTS
        self.m, self.dt, self.eps = m, dt, eps
        # Column j of A holds 1 + m entries, and the view _ax_j[j, k] maps J[k, j] to its slot in
        # A's CSC data vector.
        rows = np.column_stack([np.arange(n), np.tile(np.arange(n, n + m), (n, 1))])
        self._a_mat = sp.csc_matrix(
            (np.ones(rows.size), rows.ravel(), np.arange(0, rows.size + 1, 1 + m)), shape=(n + m, n)
        )
        self._ax = self._a_mat.data.copy()
        self._ax_j = self._ax.reshape(n, 1 + m)[:, 1:]
        self._l, self._u = np.full(n + m, -_OSQP_INF), np.full(n + m, _OSQP_INF)
        self._qvec = np.zeros(n)
        self.osqp = self._setup(self._a_mat)
        self._rho = float(self.osqp.settings.rho)
        self._rho_moved = False
        self._x0, self._y0 = np.zeros(n), np.zeros(n + m)
        self._solved = int(osqp.SolverStatus.OSQP_SOLVED)
        self._quiet = contextlib.redirect_stdout(_Discard())

    def _setup(self, a_mat: sp.csc_matrix) -> Any:
        solver = osqp.OSQP()
        solver.setup(
            sp.identity(N_JOINTS, format="csc"),
            self._qvec,
            a_mat,
            self._l,
            self._u,
            verbose=False,
            polishing=True,
            warm_starting=True,
            eps_abs=self.eps,
            eps_rel=self.eps,
            scaling=0,
        )
        return solver

    def cold(self) -> None:
        """Put the solver back in its initial state: zero warm start, initial ``rho``."""
        if self._rho_moved:
            self.osqp.update_settings(rho=self._rho)
            self._rho_moved = False
        self.osqp.warm_start(x=self._x0, y=self._y0)

    def _load(
        self, cmd: np.ndarray, jac_z: np.ndarray, lb: list[float], ub: list[float], rhs: list[float]
    ) -> None:
        n = N_JOINTS
        # Each barrier row scaled to unit norm: OSQP's own scaling is off (it keeps state from
        # one update to the next, which made the answers depend on the previous problem).
        norms = np.sqrt(np.einsum("ij,ij->i", jac_z, jac_z))
        norms[norms < 1e-12] = 1.0
        np.divide(jac_z.T, -norms, out=self._ax_j)
        self._l[:n] = lb
        self._u[:n] = ub
        self._u[n:] = rhs
        self._u[n:] /= norms * self.dt
        np.negative(cmd, out=self._qvec)

    def solve(
        self,
        cmd: np.ndarray,
        jac_z: np.ndarray,
        lb: list[float],
        ub: list[float],
        rhs: list[float],
    ) -> list[float]:
        """Solve the full QP from the solver's initial state; return ``x`` clipped into the box.

        Args:
            cmd: Requested joint velocity (7,) [rad/s].
            jac_z: z-rows of the guarded points' Jacobians (m, 7) [m/rad].
            lb: Lower box bounds [rad/s].
            ub: Upper box bounds [rad/s].
            rhs: Right-hand sides of the barrier rows [m].

        Raises:
            SolverFault: On a solver error, a status other than solved, or a malformed answer.
        """
        self._load(cmd, jac_z, lb, ub, rhs)
        try:
            self.osqp.update(q=self._qvec, l=self._l, u=self._u, Ax=self._ax)
            self.cold()
        except Exception as err:  # whatever goes wrong inside the solver must fail closed
            raise SolverFault(f"solver error: {type(err).__name__}: {err}") from err
        return self._run(self.osqp, cmd, lb, ub, persistent=True)

    def fresh(
        self,
        cmd: np.ndarray,
        jac_z: np.ndarray,
        lb: list[float],
        ub: list[float],
        rhs: list[float],
    ) -> list[float]:
        """Solve the same QP with a new OSQP setup that is used once (the cold retry).

        Raises:
            SolverFault: As :meth:`solve`.
        """
        self._load(cmd, jac_z, lb, ub, rhs)
        a_mat = self._a_mat.copy()
        a_mat.data[:] = self._ax
        try:
            solver = self._setup(a_mat)
        except Exception as err:
            raise SolverFault(f"solver error: {type(err).__name__}: {err}") from err
        return self._run(solver, cmd, lb, ub, persistent=False)

    def _run(
        self, solver: Any, cmd: np.ndarray, lb: list[float], ub: list[float], persistent: bool
    ) -> list[float]:
        n = N_JOINTS
        try:
            with self._quiet:  # osqp 1.x prints "Polishing not needed" whatever verbose says
                res = solver.solve(raise_error=False)
            status, message = int(res.info.status_val), str(res.info.status)
            if persistent and int(getattr(res.info, "rho_updates", 0)) > 0:
                self._rho_moved = True
            # With no active row OSQP skips polishing and leaves the eps-accurate ADMM iterate;
            # the reduced KKT system it would solve is then P x = -q, i.e. x = command.
            exact = int(res.info.status_polish) == _POLISH_NO_ACTIVE_SET
            x = cmd if exact else np.asarray(res.x, dtype=float)
        except Exception as err:  # whatever goes wrong inside the solver must fail closed
            raise SolverFault(f"solver error: {type(err).__name__}: {err}") from err
        if status != self._solved:
            raise SolverFault(f"solver status: {message}")
        if x.shape != (n,):
            raise SolverFault(f"solver returned shape {x.shape}")
        # max(v, lo) returns v when v is NaN (only a larger later argument replaces the first),
        # so a NaN answer stays NaN here and fails the verification.
        box = zip(x.tolist(), lb, ub, strict=True)
        return [min(max(v, lo), hi) for v, lo, hi in box]
