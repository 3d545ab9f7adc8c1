"""The keyboard in PyBullet's GUI window: held keys to a Cartesian command.

The mapping from key events to a command is the pure function
:func:`keys_to_command`, testable without a window.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from robot import gui
from robot.errors import SimulationError
from study.trial.devices.base import Device, DeviceError
from study.trial.teleop import JoystickCommand

ESCAPE = gui.KEY_ESCAPE
"""PyBullet's key code for Esc (see :class:`KeyboardConfig` before relying on it)."""

UNMAPPED_KEY = gui.KEY_UNMAPPED
"""PyBullet reports every key it has no code for (Page Up on Linux, End...) as -1."""


@dataclass(frozen=True)
class KeyboardConfig:
    """Which PyBullet key codes drive which axis, the gripper and the stop.

    Key codes are those of :func:`robot.gui.keyboard_events`: ASCII for letters,
    space and Esc, ``robot.gui.KEY_*`` for the others. A held key commands ``speed`` along its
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

    x_plus: tuple[int, ...] = (gui.KEY_UP_ARROW,)
    x_minus: tuple[int, ...] = (gui.KEY_DOWN_ARROW,)
    y_plus: tuple[int, ...] = (gui.KEY_LEFT_ARROW,)
    y_minus: tuple[int, ...] = (gui.KEY_RIGHT_ARROW,)
    z_plus: tuple[int, ...] = (gui.KEY_PAGE_UP, ord("e"))
    z_minus: tuple[int, ...] = (gui.KEY_PAGE_DOWN, ord("q"))
    gripper: tuple[int, ...] = (gui.KEY_SPACE,)
    stop: tuple[int, ...] = (gui.KEY_RETURN, ESCAPE)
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
        events: Key code -> state flags, as :func:`robot.gui.keyboard_events` returns.
        config: The key mapping.
    """

    def held(keys: tuple[int, ...]) -> bool:
        return any(events.get(k, 0) & gui.KEY_IS_DOWN for k in keys)

    def hit(keys: tuple[int, ...]) -> bool:
        flags = gui.KEY_IS_DOWN | gui.KEY_WAS_TRIGGERED | gui.KEY_WAS_RELEASED
        return any(events.get(k, 0) & flags for k in keys)

    pairs = ((config.x_plus, config.x_minus), (config.y_plus, config.y_minus))
    u = [float(held(plus)) - float(held(minus)) for plus, minus in pairs]
    u.append(float(held(config.z_plus)) - float(held(config.z_minus)))
    return JoystickCommand(
        config.speed * np.array(u), button=hit(config.gripper), stop=hit(config.stop)
    )


class KeyboardDevice(Device):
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
        if not gui.is_connected(self.client):
            raise DeviceError(f"KeyboardDevice: PyBullet client {self.client} is not connected")
        method = gui.connection_method(self.client)
        if method != gui.GUI_METHOD:
            raise DeviceError(
                f"KeyboardDevice needs a PyBullet GUI client (connection method {gui.GUI_METHOD}); "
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
            events = gui.keyboard_events(self.client)
        except SimulationError as exc:
            raise DeviceError(
                f"the PyBullet GUI (client {self.client}) is gone: its window was closed "
                f"(Esc closes it; stop with Return instead) ({exc})"
            ) from exc
        return keys_to_command(events, self.config)
