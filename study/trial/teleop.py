"""The participant's side of the control step: joystick commands and what a participant sees.

A participant (simulated, or a person at a device: :class:`DeviceParticipant`)
turns an :class:`Observation` into a :class:`JoystickCommand`: a Cartesian
translation in [-1, 1]^3 and a gripper button. :func:`joystick_to_joint` is the
teleoperation interface that turns that command into the joint velocity ``a_H``
the assistant and the recordings see (DESIGN §2: ``a_H = J⁺(q) · v_max · u_H``).

Two mappings (:data:`MAPPINGS`, :func:`interface_config`): sari's (the
default: the hand held pointing down and a pull towards the home posture while
the participant pushes) and the authors' (their scripts: translation only,
:data:`AUTHORS_SPEED` per axis at full deflection, an axis below
:data:`AUTHORS_DEADBAND` counts as zero, the twist's rotation zero, no
posture term).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from study.errors import StudyError

if TYPE_CHECKING:
    from robot.panda import Panda
    from study.trial.tasks import Task


@dataclass(frozen=True)
class JoystickCommand:
    """One reading of the participant's input.

    Attributes:
        translation: Commanded end-effector direction and speed, each axis in
            [-1, 1] (x away from the robot, y to its left, z up); 1 is full
            deflection, i.e. the interface's maximum speed.
        button: Gripper button held (grasp/release).
        stop: The participant or experimenter asked to end the trial (Esc).
    """

    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    button: bool = False
    stop: bool = False

    def __post_init__(self) -> None:
        """Validate and freeze the translation."""
        u = np.array(self.translation, dtype=float)
        if u.shape != (3,):
            raise StudyError(f"JoystickCommand.translation: expected 3 values, got shape {u.shape}")
        x, y, z = u.tolist()
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
            raise StudyError(f"JoystickCommand.translation must be finite, got {u}")
        if not (-1.0 <= x <= 1.0 and -1.0 <= y <= 1.0 and -1.0 <= z <= 1.0):
            u = np.clip(u, -1.0, 1.0)  # in range: clipping changes nothing
        u.setflags(write=False)
        object.__setattr__(self, "translation", u)
        # clipping keeps an axis's sign, so the unclipped values tell (not a field: not compared)
        object.__setattr__(self, "_active", x != 0.0 or y != 0.0 or z != 0.0)

    @property
    def active(self) -> bool:
        """Whether any axis is deflected."""
        active: bool = self.__dict__["_active"]
        return active


IDLE = JoystickCommand()
"""No input: the hand is off the joystick."""


@dataclass(frozen=True)
class Observation:
    """What a participant perceives at one control step.

    Attributes:
        t: Time since the trial started [s].
        ee: End-effector position [m].
        ee_velocity: End-effector velocity over the last step [m/s].
        grasped: Whether the hand holds the drawer handle or the glass.
        progress: Task progress in [0, 1].
        target: Where the task wants the hand now [m] (the participant knows its task).
    """

    t: float
    ee: np.ndarray
    ee_velocity: np.ndarray
    grasped: bool
    progress: float
    target: np.ndarray


class Participant(ABC):
    """Anything that produces joystick commands during a trial."""

    @abstractmethod
    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Prepare for a new trial of ``task``; all randomness comes from ``rng``."""

    @abstractmethod
    def command(self, obs: Observation) -> JoystickCommand:
        """The command for this control step."""

    def end_trial(  # noqa: B027 - optional hook
        self, success: bool, assisted: bool, task: str | None = None
    ) -> None:
        """Told after each trial (of ``task``) how it went (simulated participants may adapt)."""


@runtime_checkable
class InputDevice(Protocol):
    """A physical or replayed input device read once per control step."""

    def read(self) -> JoystickCommand:
        """The current command."""
        ...

    def close(self) -> None:
        """Release the device."""
        ...


class DeviceParticipant(Participant):
    """A person at an input device (joystick, keyboard, or a replayed log)."""

    def __init__(self, device: InputDevice) -> None:
        self.device = device

    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Nothing to prepare: the person knows the task."""

    def command(self, obs: Observation) -> JoystickCommand:
        """Read the device."""
        return self.device.read()


MAPPINGS = ("sari", "authors")
"""The teleoperation mappings a protocol's ``interface.mapping`` may name."""
AUTHORS_SPEED = 0.1
"""The authors' hand speed per axis at full deflection [m/s] (``scaling_trans``)."""
AUTHORS_DEADBAND = 0.1
"""The authors' per-axis deadband [full deflection]: an axis below it counts as zero."""


@dataclass(frozen=True)
class InterfaceConfig:
    """The teleoperation interface between the joystick and the arm.

    Attributes:
        max_speed: End-effector speed at full deflection [m/s].
        orientation_gain: Gain [1/s] holding the gripper pointing down while
            the participant pushes.
        posture_gain: Null-space gain [1/s] towards the home posture while pushing.
        axis_deadband: Per-axis deadband [full deflection]: an axis whose
            deflection is below it is zeroed, the others pass unchanged
            (0: none, sari's; the device's own radial deadband is apart).
    """

    max_speed: float = 0.15
    orientation_gain: float = 2.0
    posture_gain: float = 1.0
    axis_deadband: float = 0.0

    def __post_init__(self) -> None:
        """Reject non-positive speeds, negative gains and a deadband outside [0, 1)."""
        if not self.max_speed > 0:
            raise StudyError(f"InterfaceConfig.max_speed must be > 0, got {self.max_speed}")
        if self.orientation_gain < 0 or self.posture_gain < 0:
            raise StudyError("InterfaceConfig gains must be >= 0")
        if not 0 <= self.axis_deadband < 1:
            raise StudyError(
                f"InterfaceConfig.axis_deadband must be in [0, 1), got {self.axis_deadband}"
            )


def interface_config(mapping: str = "sari", max_speed: float | None = None) -> InterfaceConfig:
    """The interface of ``mapping`` (one of :data:`MAPPINGS`), at ``max_speed`` when given [m/s].

    Raises:
        StudyError: For an unknown mapping.
    """
    if mapping == "sari":
        base = InterfaceConfig()
    elif mapping == "authors":
        base = InterfaceConfig(
            max_speed=AUTHORS_SPEED,
            orientation_gain=0.0,
            posture_gain=0.0,
            axis_deadband=AUTHORS_DEADBAND,
        )
    else:
        raise StudyError(f"unknown mapping {mapping!r} (known: {', '.join(MAPPINGS)})")
    return base if max_speed is None else replace(base, max_speed=max_speed)


def joystick_to_joint(panda: Panda, cmd: JoystickCommand, config: InterfaceConfig) -> np.ndarray:
    """The human's joint-velocity command ``a_H`` [rad/s] for a joystick command.

    Idle input maps to exactly zero: the hold-orientation and posture terms act
    only while the participant pushes, so that an idle step carries no human
    action for the assistant to learn from. With a per-axis deadband, a command
    whose every axis is inside it is idle too.
    """
    if not cmd.active:
        return np.zeros(7)
    u = cmd.translation
    if config.axis_deadband > 0:
        u = np.where(np.abs(u) < config.axis_deadband, 0.0, u)
        if not np.any(u):
            return np.zeros(7)
    return panda.cartesian_to_joint(
        config.max_speed * u,
        posture_gain=config.posture_gain,
        orientation=panda.home_orientation,
        orientation_gain=config.orientation_gain,
    )
