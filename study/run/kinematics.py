"""The simulated arm's kinematics as assistants see it (:class:`assist.kinematics.Kinematics`).

The assistant is always asked at the arm's current state, so the methods read
the arm's cached point and Jacobian there; the joint mapping is the
teleoperation interface's own (:func:`study.trial.teleop.joystick_to_joint`
without the joystick), so the Bayes robot moves the hand the way a person's
command would.
"""

from __future__ import annotations

import numpy as np

from robot.panda import Panda
from study.trial.teleop import InterfaceConfig


class PandaKinematics:
    """End-effector kinematics of ``panda`` at its current state.

    Args:
        panda: The simulated arm.
        interface: The teleoperation mapping used for :meth:`to_joint`.
    """

    def __init__(self, panda: Panda, interface: InterfaceConfig | None = None) -> None:
        self.panda = panda
        self.interface = interface or InterfaceConfig()

    def position(self, q: np.ndarray) -> np.ndarray:
        """End-effector position (3,) [m] (at the current state, which ``q`` is)."""
        return self.panda.point("ee")

    def velocity(self, q: np.ndarray, a: np.ndarray) -> np.ndarray:
        """End-effector linear velocity (3,) [m/s] of the joint velocity ``a`` [rad/s]."""
        return np.asarray(self.panda.jacobian("ee")[:3] @ np.asarray(a, dtype=float))

    def to_joint(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Joint velocity (7,) [rad/s] for the end-effector velocity ``v`` (3,) [m/s]."""
        return self.panda.cartesian_to_joint(
            np.asarray(v, dtype=float),
            posture_gain=self.interface.posture_gain,
            orientation=self.panda.home_orientation,
            orientation_gain=self.interface.orientation_gain,
        )
