"""What an assistant may ask about the arm's kinematics, without a simulator (a Protocol).

The study side implements :class:`Kinematics` on the simulated arm (its
current state); assistants that reason in end-effector space (Bayes) take one.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Kinematics(Protocol):
    """End-effector position, commanded velocity, and Cartesian-to-joint mapping at ``q``."""

    def position(self, q: np.ndarray) -> np.ndarray:
        """End-effector position (3,) [m] at joint positions ``q`` (7,) [rad]."""
        ...

    def velocity(self, q: np.ndarray, a: np.ndarray) -> np.ndarray:
        """End-effector linear velocity (3,) [m/s] of the joint velocity ``a`` (7,) [rad/s]."""
        ...

    def to_joint(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Joint velocity (7,) [rad/s] that moves the end effector at ``v`` (3,) [m/s]."""
        ...
