"""Input devices for real participants, one file each.

- :mod:`~study.trial.devices.base`: :class:`DeviceError` and the open/closed bookkeeping.
- :mod:`~study.trial.devices.joystick`: a gamepad through pygame (:func:`map_axes`).
- :mod:`~study.trial.devices.keyboard`: keys in PyBullet's GUI window (:func:`keys_to_command`).
- :mod:`~study.trial.devices.replay`: a recorded command log played back.
"""

from study.trial.devices.base import Device, DeviceError
from study.trial.devices.joystick import JoystickConfig, JoystickDevice, map_axes
from study.trial.devices.keyboard import (
    ESCAPE,
    UNMAPPED_KEY,
    KeyboardConfig,
    KeyboardDevice,
    keys_to_command,
)
from study.trial.devices.replay import ReplayDevice

__all__ = [
    "ESCAPE",
    "UNMAPPED_KEY",
    "Device",
    "DeviceError",
    "JoystickConfig",
    "JoystickDevice",
    "KeyboardConfig",
    "KeyboardDevice",
    "ReplayDevice",
    "keys_to_command",
    "map_axes",
]
