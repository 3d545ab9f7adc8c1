"""Settings and answers of the safety filter: :class:`FilterConfig`, :class:`FilterResult`."""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from robot.command import SafeCommand
from robot.errors import RobotError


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


class FilterStatus(enum.IntEnum):
    """Outcome of one filter call."""

    PASS = 0  # command unchanged
    CLAMPED = 1  # command modified by the constraints
    FAULT = 2  # fail-safe command used


class FilterResult(NamedTuple):
    """Answer of one filter call (a NamedTuple: made every control step, it must be cheap).

    Attributes:
        command: The safe joint velocity, shape (7,) [rad/s].
        status: Whether the command passed, was clamped, or was replaced by the fail-safe.
        active: Names of the binding rows, e.g. ``"velocity[3]"`` or ``"workspace[ee]"``;
            ``"recovery[3]"`` or ``"recovery[workspace[ee]]"`` for a row the state is beyond and
            the command brings it back to.
        solve_us: Wall time of the call [us].
        fault: Reason of the fault when ``status`` is FAULT, else None.
        safe: The same command as the arm accepts it (:meth:`robot.panda.Panda.apply`).
    """

    command: np.ndarray
    status: FilterStatus
    active: tuple[str, ...]
    solve_us: float
    fault: str | None
    safe: SafeCommand
