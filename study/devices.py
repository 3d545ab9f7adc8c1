"""Input devices for real participants: a gamepad, the keyboard in PyBullet's GUI, a replay.

Every device turns what a person does into a :class:`~study.interface.JoystickCommand`
once per control step (``read()``) and satisfies :class:`~study.interface.InputDevice`.
The mapping from raw device state to a command is a pure function per device
(:func:`map_axes`, :func:`keys_to_command`) so that it can be tested without hardware.

Sign convention, shared with the rest of the harness: table x points away from
the robot, y to its left, z up. The participant is assumed to sit behind the
robot, looking the way it looks, so "stick forward" and the up arrow mean +x and
"stick left" and the left arrow mean +y.

pygame is imported only when a :class:`JoystickDevice` is built, so importing this
module needs neither pygame's display nor a joystick.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Self

import numpy as np

from robot._bullet import pb
from study.errors import StudyError
from study.interface import JoystickCommand

if TYPE_CHECKING:
    from pygame.joystick import JoystickType

ESCAPE = 27
"""PyBullet's key code for Esc (see :class:`KeyboardConfig` before relying on it)."""

UNMAPPED_KEY = -1
"""PyBullet reports every key it has no code for (Page Up on Linux, End...) as -1."""


class DeviceError(StudyError):
    """An input device is missing, misconfigured, disconnected or closed."""


class _Device:
    """Closed-state bookkeeping shared by the devices (read after close is an error)."""

    _closed = False

    def _check_open(self) -> None:
        if self._closed:
            raise DeviceError(f"{type(self).__name__} is closed; create a new one to read again")

    def close(self) -> None:
        """Release the device (idempotent); reading afterwards raises :class:`DeviceError`."""
        self._closed = True

    def __enter__(self) -> Self:
        """Use the device as a context manager that closes it."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the device."""
        self.close()


# --------------------------------------------------------------------------- gamepad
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


class JoystickDevice(_Device):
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


# --------------------------------------------------------------------------- keyboard
@dataclass(frozen=True)
class KeyboardConfig:
    """Which PyBullet key codes drive which axis, the gripper and the stop.

    Key codes are those of ``pb.getKeyboardEvents()``: ASCII for letters, space
    and Esc, ``pb.B3G_*`` for the others. A held key commands ``speed`` along its
    axis; opposite keys held together cancel.

    Attributes:
        x_plus: Keys for +x (away from the robot).
        x_minus: Keys for -x (towards the robot).
        y_plus: Keys for +y (the robot's left).
        y_minus: Keys for -y.
        z_plus: Keys for +z (up). PyBullet's Linux window reports Page Up as
            -1 (unmapped), so the letter ``e`` is the one that works there.
        z_minus: Keys for -z (down); ``q`` on Linux for the same reason.
        gripper: Keys for the gripper button.
        stop: Keys that end the trial. Return is the reliable one: in PyBullet's
            GUI, Esc closes the window (and so the physics client) before the
            key reaches the program.
        speed: Deflection a held key commands, in (0, 1].
    """

    x_plus: tuple[int, ...] = (pb.B3G_UP_ARROW,)
    x_minus: tuple[int, ...] = (pb.B3G_DOWN_ARROW,)
    y_plus: tuple[int, ...] = (pb.B3G_LEFT_ARROW,)
    y_minus: tuple[int, ...] = (pb.B3G_RIGHT_ARROW,)
    z_plus: tuple[int, ...] = (pb.B3G_PAGE_UP, ord("e"))
    z_minus: tuple[int, ...] = (pb.B3G_PAGE_DOWN, ord("q"))
    gripper: tuple[int, ...] = (pb.B3G_SPACE,)
    stop: tuple[int, ...] = (pb.B3G_RETURN, ESCAPE)
    speed: float = 1.0

    _ROLES = ("x_plus", "x_minus", "y_plus", "y_minus", "z_plus", "z_minus", "gripper", "stop")

    def __post_init__(self) -> None:
        """Coerce key lists to tuples; reject a key with two roles and the unmapped code."""
        owner: dict[int, str] = {}
        for role in self._ROLES:
            keys = tuple(getattr(self, role))
            for key in keys:
                if not isinstance(key, int):
                    raise DeviceError(f"KeyboardConfig.{role}: key codes are ints, got {key!r}")
                if key == UNMAPPED_KEY:
                    raise DeviceError(
                        f"KeyboardConfig.{role}: -1 is PyBullet's code for every unmapped key"
                    )
                if key in owner and owner[key] != role:
                    raise DeviceError(
                        f"KeyboardConfig: key {key} is in both {owner[key]} and {role}"
                    )
                owner[key] = role
            object.__setattr__(self, role, keys)
        if not 0.0 < self.speed <= 1.0:
            raise DeviceError(f"KeyboardConfig.speed must be in (0, 1], got {self.speed}")


def keys_to_command(events: Mapping[int, int], config: KeyboardConfig) -> JoystickCommand:
    """The command for one poll of PyBullet's keyboard events.

    Motion follows the keys held now (``KEY_IS_DOWN``); a key that was only
    released since the last poll moves nothing. The gripper and stop keys also
    count when they were pressed or released since the last poll
    (``KEY_WAS_TRIGGERED`` or ``KEY_WAS_RELEASED``): PyBullet reports a tap that
    fell between two polls as released only, and a quick tap must not be lost.

    Args:
        events: Key code -> state flags, as ``pb.getKeyboardEvents()`` returns.
        config: The key mapping.
    """

    def held(keys: tuple[int, ...]) -> bool:
        return any(events.get(k, 0) & pb.KEY_IS_DOWN for k in keys)

    def hit(keys: tuple[int, ...]) -> bool:
        flags = pb.KEY_IS_DOWN | pb.KEY_WAS_TRIGGERED | pb.KEY_WAS_RELEASED
        return any(events.get(k, 0) & flags for k in keys)

    pairs = ((config.x_plus, config.x_minus), (config.y_plus, config.y_minus))
    u = [float(held(plus)) - float(held(minus)) for plus, minus in pairs]
    u.append(float(held(config.z_plus)) - float(held(config.z_minus)))
    return JoystickCommand(
        config.speed * np.array(u), button=hit(config.gripper), stop=hit(config.stop)
    )


class KeyboardDevice(_Device):
    """The keyboard, read through the PyBullet GUI window that shows the scene.

    Keys reach PyBullet only while its window has the focus. Commands are
    deflections in [-1, 1] per table axis (see :class:`KeyboardConfig`). The
    device does not own the physics client: closing it leaves the scene open.

    Args:
        client: A PyBullet GUI client id (``scene.client`` of ``Scene(gui=True)``).
        config: The key mapping.

    Raises:
        DeviceError: When ``client`` is not a connected GUI client.
    """

    def __init__(self, client: int, config: KeyboardConfig | None = None) -> None:
        self.client = int(client)
        self.config = config or KeyboardConfig()
        if not pb.isConnected(self.client):
            raise DeviceError(f"KeyboardDevice: PyBullet client {self.client} is not connected")
        method = pb.getConnectionInfo(self.client)["connectionMethod"]
        if method != pb.GUI:
            raise DeviceError(
                f"KeyboardDevice needs a PyBullet GUI client (connection method {pb.GUI}); "
                f"client {self.client} has method {method} (open the scene with gui=True)"
            )

    def read(self) -> JoystickCommand:
        """The command from the keys held now.

        Raises:
            DeviceError: When the GUI window was closed (Esc closes it) or the
                device is closed.
        """
        self._check_open()
        try:
            events = pb.getKeyboardEvents(physicsClientId=self.client)
        except pb.error as exc:
            raise DeviceError(
                f"the PyBullet GUI (client {self.client}) is gone: its window was closed "
                f"(Esc closes it; stop with Return instead) ({exc})"
            ) from exc
        return keys_to_command(events, self.config)


# --------------------------------------------------------------------------- replay
class ReplayDevice(_Device):
    """A recorded sequence of commands, played back one per :meth:`read`.

    After the last recorded command every read returns an idle command with
    ``stop=True``, so a replayed trial ends when its record does.

    Args:
        translations: Recorded ``u_H`` (N, 3), each value in [-1, 1]
            (dimensionless deflection).
        buttons: Recorded gripper button (N,), bool or 0/1; all released when omitted.

    Raises:
        DeviceError: On wrong shapes, non-finite values, translations outside
            [-1, 1] or buttons other than 0/1.
    """

    def __init__(self, translations: np.ndarray, buttons: np.ndarray | None = None) -> None:
        try:
            u = np.array(translations, dtype=float)
        except (TypeError, ValueError) as exc:
            raise DeviceError(
                f"ReplayDevice: translations are not a numeric array: {exc}"
            ) from None
        if u.ndim != 2 or u.shape[1] != 3:
            raise DeviceError(f"ReplayDevice: translations must have shape (N, 3), got {u.shape}")
        if not np.all(np.isfinite(u)):
            raise DeviceError("ReplayDevice: translations contain NaN or inf")
        if np.any(np.abs(u) > 1.0):
            raise DeviceError(
                f"ReplayDevice: translations must lie in [-1, 1], got values up to "
                f"{float(np.abs(u).max()):.3g}"
            )
        n = u.shape[0]
        if buttons is None:
            b = np.zeros(n, dtype=bool)
        else:
            raw = np.asarray(buttons)
            if raw.shape != (n,):
                raise DeviceError(
                    f"ReplayDevice: buttons must have shape ({n},) to match the translations, "
                    f"got {raw.shape}"
                )
            if raw.dtype != bool and not np.all(np.isin(raw, (0, 1))):
                raise DeviceError("ReplayDevice: buttons must be bool or 0/1")
            b = raw.astype(bool)
        u.setflags(write=False)
        b.setflags(write=False)
        self._u, self._b = u, b
        self._next = 0

    @classmethod
    def from_arrays(cls, u_h: np.ndarray, button: np.ndarray | None = None) -> ReplayDevice:
        """Replay the ``u_H`` and button columns of a recording (same as the constructor)."""
        return cls(u_h, button)

    @property
    def remaining(self) -> int:
        """Recorded commands not yet read."""
        return len(self._u) - self._next

    def read(self) -> JoystickCommand:
        """The next recorded command, or an idle stop once the record is exhausted.

        Raises:
            DeviceError: When the device is closed.
        """
        self._check_open()
        if self._next >= len(self._u):
            return JoystickCommand(stop=True)
        i = self._next
        self._next += 1
        return JoystickCommand(self._u[i], button=bool(self._b[i]))


__all__ = [
    "DeviceError",
    "JoystickConfig",
    "JoystickDevice",
    "KeyboardConfig",
    "KeyboardDevice",
    "ReplayDevice",
    "keys_to_command",
    "map_axes",
]
