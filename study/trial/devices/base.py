"""What every input device shares: its error and open/closed bookkeeping.

Devices turn what a person does into a :class:`~study.trial.teleop.JoystickCommand`
once per control step (``read()``) and satisfy :class:`~study.trial.teleop.InputDevice`.
Sign convention, shared with the rest of the harness: table x points away from
the robot, y to its left, z up. The participant is assumed to sit behind the
robot, looking the way it looks, so "stick forward" and the up arrow mean +x and
"stick left" and the left arrow mean +y.
"""

from __future__ import annotations

from typing import Self

from study.errors import StudyError


class DeviceError(StudyError):
    """An input device is missing, misconfigured, disconnected or closed."""


class Device:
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
