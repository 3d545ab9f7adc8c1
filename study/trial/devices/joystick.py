"""A gamepad read through pygame: sticks to a Cartesian command, buttons to gripper and stop.

The mapping from raw axes and buttons to a command is the pure function
:func:`map_axes`, testable without hardware. pygame is imported only when a
:class:`JoystickDevice` is built, so importing this module needs neither
pygame's display nor a joystick.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from study.trial.devices.base import Device, DeviceError
from study.trial.teleop import JoystickCommand

if TYPE_CHECKING:
    from pygame.joystick import JoystickType


@dataclass(frozen=True)
class JoystickConfig:
    """How a gamepad's axes and buttons map to a command.

    The defaults suit an Xbox-layout pad (and a DualShock/DualSense) under Linux,
    as pygame's joystick API numbers them: axis 0 is the left stick's horizontal,
    axis 1 its vertical, axis 4 the right stick's vertical (on Windows through
    XInput the right stick's vertical is axis 3). pygame reports a stick pushed
    up or left as negative, hence the inversions: left stick forward -> +x,
    left stick left -> +y, right stick forward -> +z.

    Attributes:
        axes: pygame axis index driving table x, y and z.
        invert: Per table axis, whether to flip the raw axis's sign.
        deadband: Radial deadband on the mapped 3-vector, a fraction of full
            deflection in [0, 1). Deflections whose norm is at most this give
            exactly zero; larger ones are rescaled to ``(|u| - deadband) /
            (1 - deadband)`` along the same direction, so the output is
            continuous and full deflection stays full.
        gripper_button: pygame button index of the gripper button (A / Cross).
        stop_button: pygame button index that ends the trial (Start on an
            Xbox-layout pad), or None for no stop button.
        device_index: Which of the connected joysticks to open (pygame's order).
    """

    axes: tuple[int, int, int] = (1, 0, 4)
    invert: tuple[bool, bool, bool] = (True, True, True)
    deadband: float = 0.1
    gripper_button: int = 0
    stop_button: int | None = 7
    device_index: int = 0

    def __post_init__(self) -> None:
        """Coerce sequences to tuples and reject impossible mappings."""
        axes = tuple(self.axes)
        invert = tuple(bool(v) for v in self.invert)
        if len(axes) != 3 or len(invert) != 3:
            raise DeviceError(
                f"JoystickConfig: axes and invert need 3 entries (x, y, z), "
                f"got {len(axes)} and {len(invert)}"
            )
        for role, index in zip("xyz", axes, strict=True):
            if not isinstance(index, int) or index < 0:
                raise DeviceError(
                    f"JoystickConfig.axes: axis for {role} must be an int >= 0, got {index!r}"
                )
        if len(set(axes)) != 3:
            raise DeviceError(f"JoystickConfig.axes: one axis drives two table axes {axes}")
        if not 0.0 <= self.deadband < 1.0:
            raise DeviceError(f"JoystickConfig.deadband must be in [0, 1), got {self.deadband}")
        buttons = {"gripper_button": self.gripper_button, "stop_button": self.stop_button}
        for name, button in buttons.items():
            if button is None and name == "stop_button":
                continue
            if not isinstance(button, int) or button < 0:
                raise DeviceError(f"JoystickConfig.{name} must be an int >= 0, got {button!r}")
        if self.gripper_button == self.stop_button:
            raise DeviceError(
                f"JoystickConfig: button {self.gripper_button} is both the gripper and the stop "
                "button"
            )
        if not isinstance(self.device_index, int) or self.device_index < 0:
            raise DeviceError(
                f"JoystickConfig.device_index must be an int >= 0, got {self.device_index!r}"
            )
        object.__setattr__(self, "axes", axes)
        object.__setattr__(self, "invert", invert)


def _radial_deadband(u: np.ndarray, deadband: float) -> np.ndarray:
    norm = float(np.linalg.norm(u))
    if norm <= deadband:
        return np.zeros_like(u)
    return u * ((norm - deadband) / (1.0 - deadband) / norm)


def _pressed(buttons: Sequence[int | bool], index: int, role: str) -> bool:
    if index >= len(buttons):
        raise DeviceError(
            f"joystick button {index} ({role}) is out of range: the device has "
            f"{len(buttons)} buttons (valid: 0..{len(buttons) - 1})"
        )
    return bool(buttons[index])


def map_axes(
    axes: Sequence[float], buttons: Sequence[int | bool], config: JoystickConfig
) -> JoystickCommand:
    """The command for one reading of a gamepad's raw state.

    Raw axes are clipped to [-1, 1] (a miscalibrated pad may overshoot), picked
    and sign-flipped per ``config``, passed through the radial deadband and
    clipped again per axis (a diagonal at full deflection has a norm above 1).

    Args:
        axes: Raw axis values as pygame reports them, nominally in [-1, 1].
        buttons: Raw button states (truthy = pressed).
        config: The mapping.

    Raises:
        DeviceError: When the config names an axis or button the device does
            not have, or an axis value is not finite.
    """
    n = len(axes)
    raw = np.empty(3)
    for k, (role, index) in enumerate(zip("xyz", config.axes, strict=True)):
        if index >= n:
            raise DeviceError(
                f"joystick axis {index} (table {role}) is out of range: the device has "
                f"{n} axes (valid: 0..{n - 1})"
            )
        raw[k] = float(axes[index])
    if not np.all(np.isfinite(raw)):
        raise DeviceError(f"joystick axes {config.axes} gave non-finite values {raw.tolist()}")
    sign = np.where(config.invert, -1.0, 1.0)
    u = _radial_deadband(sign * np.clip(raw, -1.0, 1.0), config.deadband)
    button = _pressed(buttons, config.gripper_button, "gripper")
    stop = config.stop_button is not None and _pressed(buttons, config.stop_button, "stop")
    return JoystickCommand(np.clip(u, -1.0, 1.0), button=button, stop=stop)


def _import_pygame() -> ModuleType:
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError as exc:  # pragma: no cover - pygame is a dependency
        raise DeviceError(f"the joystick needs pygame ({exc}); pip install 'pygame>=2.5'") from exc
    return pygame


@contextlib.contextmanager
def _env_default(name: str, value: str) -> Iterator[None]:
    """Set an environment variable for the block unless the user set it already."""
    if name in os.environ:
        yield
        return
    os.environ[name] = value
    try:
        yield
    finally:
        os.environ.pop(name, None)


class JoystickDevice(Device):
    """A gamepad read through pygame (SDL 2).

    Each :meth:`read` drains pygame's event queue (which also makes SDL refresh
    the joystick's state) and maps the current axes and buttons with
    :func:`map_axes`. Commands are deflections in [-1, 1] per table axis
    (dimensionless; the interface turns them into a speed).

    pygame only refreshes joystick state while its video subsystem runs, so the
    device starts it with SDL's ``dummy`` driver (no window; a driver the user
    chose in ``SDL_VIDEODRIVER`` is respected) and stops it again on close if it
    was the one to start it. Joystick events are allowed while another window
    (PyBullet's GUI) has the focus. pygame's joystick subsystem is process-wide:
    use one device at a time.

    Args:
        config: Axis and button mapping and which joystick to open.

    Raises:
        DeviceError: When no joystick is connected, ``config.device_index`` is
            out of range, or the config names axes or buttons the pad lacks.
    """

    def __init__(self, config: JoystickConfig | None = None) -> None:
        self.config = config or JoystickConfig()
        pygame = self._pygame = _import_pygame()
        self._owns_display = not pygame.display.get_init()
        with (
            _env_default("SDL_VIDEODRIVER", "dummy"),
            _env_default("SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", "1"),
        ):
            try:
                if self._owns_display:
                    pygame.display.init()
                pygame.joystick.init()
            except pygame.error as exc:
                self._shutdown()
                raise DeviceError(f"pygame could not start its joystick support: {exc}") from exc
        try:
            self._joystick = self._open()
        except BaseException:
            self._shutdown()
            raise
        self.name = self._joystick.get_name()
        """The device's name as SDL reports it."""

    def _open(self) -> JoystickType:
        pygame = self._pygame
        count = pygame.joystick.get_count()
        index = self.config.device_index
        if count == 0:
            raise DeviceError(
                "no joystick connected (pygame sees 0 devices); plug one in or use --input keyboard"
            )
        if index >= count:
            raise DeviceError(
                f"JoystickConfig.device_index {index} is out of range: pygame sees {count} "
                f"joystick(s) (valid: 0..{count - 1})"
            )
        joystick: JoystickType = pygame.joystick.Joystick(index)
        joystick.init()
        self._instance_id = joystick.get_instance_id()
        # Check the mapping against the pad now rather than at the first read mid-trial.
        map_axes([0.0] * joystick.get_numaxes(), [False] * joystick.get_numbuttons(), self.config)
        return joystick

    def read(self) -> JoystickCommand:
        """The command from the pad's current state.

        Raises:
            DeviceError: When the pad was unplugged or the device is closed.
        """
        self._check_open()
        pygame = self._pygame
        try:
            for event in pygame.event.get():
                if (
                    event.type == pygame.JOYDEVICEREMOVED
                    and getattr(event, "instance_id", None) == self._instance_id
                ):
                    raise DeviceError(f"joystick {self.name!r} was disconnected")
            js = self._joystick
            axes = [js.get_axis(i) for i in range(js.get_numaxes())]
            buttons = [js.get_button(i) for i in range(js.get_numbuttons())]
        except pygame.error as exc:
            raise DeviceError(f"reading joystick {self.name!r} failed: {exc}") from exc
        return map_axes(axes, buttons, self.config)

    def _shutdown(self) -> None:
        pygame = self._pygame
        pygame.joystick.quit()
        if self._owns_display:
            pygame.display.quit()

    def close(self) -> None:
        """Quit pygame's joystick subsystem (and the display it started); idempotent."""
        if not self._closed:
            self._shutdown()
        super().close()
