"""Replay of a recorded command log, for scripted sessions and tests."""

from __future__ import annotations

import numpy as np

from study.trial.devices.base import Device, DeviceError
from study.trial.teleop import JoystickCommand


class ReplayDevice(Device):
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
