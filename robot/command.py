"""The command type the arm trusts: a joint velocity issued by the safety filter for one arm.

:meth:`robot.panda.Panda.apply` accepts a :class:`SafeCommand` and refuses a raw array, so a
trial loop cannot hand the unfiltered blend to the physics by mistake. A command records the
control period and the limits it was filtered for; the arm refuses one made for another period
or other limits, and checks again that it is finite and within the velocity limits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple, Protocol

import numpy as np

from robot.checks import real_array
from robot.errors import RobotError
from robot.limits import N_JOINTS, JointLimits


class ArmSpec(Protocol):
    """What a filter needs to know of the arm it guards (a :class:`~robot.panda.Panda` is one)."""

    @property
    def dt(self) -> float:
        """Control period [s]."""
        ...

    @property
    def limits(self) -> JointLimits:
        """Joint limits."""
        ...


class SafeCommand(NamedTuple):
    """A joint velocity that passed the safety filter (immutable; cheap to make every step).

    Made by :meth:`robot.safety.SafetyFilter.filter` (``FilterResult.safe``); use
    :meth:`unfiltered` only in tests and calibration.

    Attributes:
        velocity: Joint velocity, 7 floats [rad/s] (a tuple: nobody can change it after the
            filter).
        dt: Control period the command was filtered for [s].
        limits: Limits it was filtered against.
    """

    velocity: tuple[float, ...]
    dt: float
    limits: JointLimits

    @classmethod
    def unfiltered(cls, arm: ArmSpec, velocity: object) -> SafeCommand:
        """A command that only passes the velocity limits: for tests and calibration.

        It bypasses the position, acceleration and table rows of the filter.

        Raises:
            ShapeError: If ``velocity`` is not 7 real numbers.
            RobotError: If it is not finite or exceeds the arm's velocity limits.
        """
        v = real_array(velocity, "velocity", (N_JOINTS,))
        check_velocity(v, arm.limits)
        return cls(tuple(v.tolist()), float(arm.dt), arm.limits)


def check_velocity(v: Sequence[float] | np.ndarray, limits: JointLimits) -> None:
    """Raise :class:`RobotError` unless ``v`` is finite and within ``limits.v_max`` (1e-9 slack).

    Args:
        v: Joint velocity, 7 values [rad/s] (an array or the tuple of a :class:`SafeCommand`).
        limits: The limits to check against.
    """
    values = v.tolist() if isinstance(v, np.ndarray) else [float(x) for x in v]
    # Python floats: a NaN fails both comparisons below, an infinity the first.
    for x, top in zip(values, limits.v_max_list, strict=True):
        if not (math.isfinite(x) and abs(x) - top <= 1e-9):
            _refuse(np.array(values), limits)


def _refuse(v: np.ndarray, limits: JointLimits) -> None:
    """The error of :func:`check_velocity` for a command that failed it."""
    if not np.all(np.isfinite(v)):
        raise RobotError(f"command: non-finite joint velocity {v}")
    excess = np.abs(v) - limits.v_max
    joint = int(np.argmax(excess))
    raise RobotError(
        f"command: joint {joint} at {v[joint]:.6g} rad/s exceeds v_max = "
        f"{limits.v_max[joint]:.6g} rad/s"
    )
