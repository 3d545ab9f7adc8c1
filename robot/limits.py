"""Joint limits of the Franka Emika Panda.

Position limits are Franka's published joint limits (``franka_description``),
which are narrower than the ones in the ``pybullet_data`` URDF. Velocity and
acceleration limits are libfranka's. The torque limits are used as the maximum
motor force in simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robot.errors import RobotError

N_JOINTS = 7

_Q_MIN = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
_Q_MAX = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
_V_MAX = (2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100)
_A_MAX = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)
_TAU_MAX = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)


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
    """

    q_min: np.ndarray = field(default_factory=lambda: _frozen(_Q_MIN))
    q_max: np.ndarray = field(default_factory=lambda: _frozen(_Q_MAX))
    v_max: np.ndarray = field(default_factory=lambda: _frozen(_V_MAX))
    a_max: np.ndarray = field(default_factory=lambda: _frozen(_A_MAX))
    tau_max: np.ndarray = field(default_factory=lambda: _frozen(_TAU_MAX))

    def __post_init__(self) -> None:
        """Validate shapes and orderings, and freeze the arrays."""
        for name in ("q_min", "q_max", "v_max", "a_max", "tau_max"):
            arr = np.array(getattr(self, name), dtype=float)
            if arr.shape != (N_JOINTS,) or not np.all(np.isfinite(arr)):
                raise RobotError(f"JointLimits.{name}: expected 7 finite values, got {arr!r}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if np.any(self.q_min >= self.q_max):
            raise RobotError("JointLimits: every q_min must be below q_max")
        for name in ("v_max", "a_max", "tau_max"):
            if np.any(getattr(self, name) <= 0.0):
                raise RobotError(f"JointLimits.{name}: every value must be positive")

    @classmethod
    def franka(cls, velocity_scale: float = 1.0, acceleration_scale: float = 1.0) -> JointLimits:
        """Franka's limits with velocity and acceleration scaled down.

        Args:
            velocity_scale: Factor in (0, 1] applied to the velocity limits.
            acceleration_scale: Factor in (0, 1] applied to the acceleration limits.

        Returns:
            The scaled limits.
        """
        for name, s in (
            ("velocity_scale", velocity_scale),
            ("acceleration_scale", acceleration_scale),
        ):
            if not (0.0 < s <= 1.0):
                raise RobotError(f"{name} must be in (0, 1], got {s}")
        return cls(
            v_max=np.array(_V_MAX) * velocity_scale,
            a_max=np.array(_A_MAX) * acceleration_scale,
        )

    def contains(self, q: np.ndarray, margin: float = 0.0) -> bool:
        """Whether ``q`` lies within the position limits shrunk by ``margin`` [rad]."""
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.q_min + margin) and np.all(q <= self.q_max - margin))
