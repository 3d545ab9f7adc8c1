"""Joint limits of the Franka Emika Panda.

Position limits are Franka's published joint limits (``franka_description``),
which are narrower than the ones in the ``pybullet_data`` URDF. Velocity and
acceleration limits are libfranka's. The torque limits are used as the maximum
motor force in simulation.

Real-arm settings (off by default): libfranka's rate limiter also bounds the jerk
(7500, 3750, 5000, 6250, 7500, 10000, 10000 rad/s^3) and checks every limit less a
safety epsilon (``kLimitEps`` = 1e-3 in the limit's own unit), so a command that
sits exactly on a published limit is already rejected on the robot.
:meth:`JointLimits.franka` adds both on request. At the simulation's 50 Hz the
jerk bound cannot bind (``j_max dt`` >= 75 rad/s^2 per step, more than the
``2 a_max`` the acceleration bound lets change); at 1 kHz it does, and without it
a velocity command may change its acceleration faster than the arm accepts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from robot.errors import RobotError

N_JOINTS = 7

_Q_MIN = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
_Q_MAX = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
_V_MAX = (2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100)
_A_MAX = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)
_TAU_MAX = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
_J_MAX = (7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0)

LIBFRANKA_EPS = 1e-3
"""libfranka's ``kLimitEps``: the margin its limit checks keep from every limit."""


def _frozen(values: tuple[float, ...]) -> np.ndarray:
    arr = np.array(values, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits of the 7 arm joints.

    Attributes:
        q_min: Lower position limits [rad].
        q_max: Upper position limits [rad].
        v_max: Velocity limits [rad/s].
        a_max: Acceleration limits [rad/s^2].
        tau_max: Torque limits [Nm].
        j_max: Jerk limits [rad/s^3], or None for no jerk bound.
    """

    q_min: np.ndarray = field(default_factory=lambda: _frozen(_Q_MIN))
    q_max: np.ndarray = field(default_factory=lambda: _frozen(_Q_MAX))
    v_max: np.ndarray = field(default_factory=lambda: _frozen(_V_MAX))
    a_max: np.ndarray = field(default_factory=lambda: _frozen(_A_MAX))
    tau_max: np.ndarray = field(default_factory=lambda: _frozen(_TAU_MAX))
    j_max: np.ndarray | None = None

    def __post_init__(self) -> None:
        """Validate shapes and orderings, and freeze the arrays."""
        names = ("q_min", "q_max", "v_max", "a_max", "tau_max")
        for name in (*names, "j_max") if self.j_max is not None else names:
            arr = np.array(getattr(self, name), dtype=float)
            if arr.shape != (N_JOINTS,) or not np.all(np.isfinite(arr)):
                raise RobotError(f"JointLimits.{name}: expected 7 finite values, got {arr!r}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if np.any(self.q_min >= self.q_max):
            raise RobotError("JointLimits: every q_min must be below q_max")
        for name in ("v_max", "a_max", "tau_max", "j_max"):
            value = getattr(self, name)
            if value is not None and np.any(value <= 0.0):
                raise RobotError(f"JointLimits.{name}: every value must be positive")

    @classmethod
    def franka(
        cls,
        velocity_scale: float = 1.0,
        acceleration_scale: float = 1.0,
        *,
        jerk: bool = False,
        epsilon: float = 0.0,
    ) -> JointLimits:
        """Franka's limits with velocity and acceleration scaled down.

        Args:
            velocity_scale: Factor in (0, 1] applied to the velocity limits.
            acceleration_scale: Factor in (0, 1] applied to the acceleration (and jerk) limits.
            jerk: Add libfranka's jerk limits.
            epsilon: Subtracted from every velocity, acceleration and jerk limit after scaling,
                as libfranka's limit checks do (:data:`LIBFRANKA_EPS` on a real arm).

        Returns:
            The scaled limits.
        """
        for name, s in (
            ("velocity_scale", velocity_scale),
            ("acceleration_scale", acceleration_scale),
        ):
            if not (0.0 < s <= 1.0):
                raise RobotError(f"{name} must be in (0, 1], got {s}")
        if not (0.0 <= epsilon < 0.1):
            raise RobotError(f"epsilon must be in [0, 0.1), got {epsilon}")
        v_max = np.array(_V_MAX) * velocity_scale
        a_max = np.array(_A_MAX) * acceleration_scale
        j_max = np.array(_J_MAX) * acceleration_scale if jerk else None
        if epsilon > 0.0:
            v_max, a_max = v_max - epsilon, a_max - epsilon
            j_max = None if j_max is None else j_max - epsilon
        return cls(v_max=v_max, a_max=a_max, j_max=j_max)

    @cached_property
    def v_max_list(self) -> list[float]:
        """:attr:`v_max` as Python floats, for checks on the hot path (do not mutate)."""
        return [float(v) for v in self.v_max]

    def matches(self, other: JointLimits) -> bool:
        """Whether ``other`` holds the same limits, value for value."""
        if other is self:
            return True
        if (self.j_max is None) != (other.j_max is None):
            return False
        names = ("q_min", "q_max", "v_max", "a_max", "tau_max", "j_max")
        return all(
            np.array_equal(getattr(self, n), getattr(other, n))
            for n in names
            if getattr(self, n) is not None
        )

    def contains(self, q: np.ndarray, margin: float = 0.0) -> bool:
        """Whether ``q`` lies within the position limits shrunk by ``margin`` [rad]."""
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.q_min + margin) and np.all(q <= self.q_max - margin))
