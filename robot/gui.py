"""Public PyBullet helpers for what a GUI session and the trial loop need.

Everything outside :mod:`robot` that talks to a PyBullet client goes through here: starting and
checking a client, reading the keyboard of the GUI window (with PyBullet's key codes and state
flags, for more than one reader), drawing text and lines, and pacing a loop to the wall clock
(and measuring the rate it achieved). The participant's camera is :mod:`robot.view`. PyBullet
itself is imported without its start-up banner (see :mod:`robot._bullet`).
"""

from __future__ import annotations

import time

from robot._bullet import connect as _connect
from robot._bullet import pb
from robot.errors import SimulationError

KEY_IS_DOWN: int = pb.KEY_IS_DOWN
"""State flag: the key is held now."""
KEY_WAS_TRIGGERED: int = pb.KEY_WAS_TRIGGERED
"""State flag: the key went down since the last poll."""
KEY_WAS_RELEASED: int = pb.KEY_WAS_RELEASED
"""State flag: the key went up since the last poll."""

KEY_UP_ARROW: int = pb.B3G_UP_ARROW
KEY_DOWN_ARROW: int = pb.B3G_DOWN_ARROW
KEY_LEFT_ARROW: int = pb.B3G_LEFT_ARROW
KEY_RIGHT_ARROW: int = pb.B3G_RIGHT_ARROW
KEY_PAGE_UP: int = pb.B3G_PAGE_UP
KEY_PAGE_DOWN: int = pb.B3G_PAGE_DOWN
KEY_SPACE: int = pb.B3G_SPACE
KEY_RETURN: int = pb.B3G_RETURN
KEY_F1: int = pb.B3G_F1
KEY_ESCAPE = 27
"""Esc (ASCII); in PyBullet's GUI it closes the window before a program sees it."""
KEY_UNMAPPED = -1
"""The code PyBullet reports for every key it has no code for (Page Up on Linux, End...)."""

GUI_METHOD: int = pb.GUI
"""Connection method of a GUI client, as :func:`connection_method` reports it."""


def connect(gui: bool = False) -> int:
    """Start a PyBullet physics client: the GUI, or the headless DIRECT client.

    Returns:
        The client id (negative when PyBullet could not start one).
    """
    return _connect(gui)


def disconnect(client: int) -> None:
    """Close a physics client (nothing happens when it is not connected)."""
    _SEEN.pop(int(client), None)
    if pb.isConnected(client):
        pb.disconnect(client)


def is_connected(client: int) -> bool:
    """Whether ``client`` is a connected physics client."""
    return bool(pb.isConnected(client))


def connection_method(client: int) -> int:
    """PyBullet's connection method of a connected client (:data:`GUI_METHOD` for the GUI)."""
    return int(pb.getConnectionInfo(client)["connectionMethod"])


_SEEN: dict[int, dict[int, int]] = {}
"""Per client: the flags of every key any poll saw since :func:`keys_seen` last ran."""


def keyboard_events(client: int) -> dict[int, int]:
    """Key code -> state flags for the keys that are down or changed since the last poll.

    PyBullet clears the "triggered" and "released" flags at each poll, so a second
    reader of the same window (the experimenter's camera key) reads :func:`keys_seen`.

    Raises:
        SimulationError: When the client is gone (e.g. its window was closed); the message is
            PyBullet's.
    """
    try:
        events = dict(pb.getKeyboardEvents(physicsClientId=client))
    except pb.error as exc:
        raise SimulationError(str(exc)) from exc
    seen = _SEEN.setdefault(int(client), {})
    for key, state in events.items():
        seen[key] = seen.get(key, 0) | state
    return events


def keys_seen(client: int) -> dict[int, int]:
    """Every key's flags OR-ed over all polls since the last call (this one polls too).

    Raises:
        SimulationError: When the client is gone.
    """
    keyboard_events(client)
    return _SEEN.pop(int(client), {})


def clear_debug_items(client: int) -> None:
    """Remove every debug text and line drawn in the GUI of ``client``."""
    pb.removeAllUserDebugItems(physicsClientId=client)


class DebugText:
    """A line of text drawn in the GUI at a fixed place in the world, replaced on each show.

    Args:
        client: The physics client to draw in.
        position: Where the text starts, in the world frame [m].
        color: RGB in [0, 1].
        size: PyBullet's text size.
    """

    def __init__(
        self,
        client: int,
        position: tuple[float, float, float],
        *,
        color: tuple[float, float, float] = (0.0, 0.0, 0.0),
        size: float = 1.0,
    ) -> None:
        self.client = int(client)
        self.position = list(position)
        self.color = list(color)
        self.size = float(size)
        self.item = -1

    def show(self, text: str, position: tuple[float, float, float] | None = None) -> None:
        """Draw ``text`` in place of the previous one (at ``position`` [m] if given)."""
        if position is not None:
            self.position = list(position)
        kwargs = {"replaceItemUniqueId": self.item} if self.item >= 0 else {}
        self.item = pb.addUserDebugText(
            text,
            self.position,
            textColorRGB=self.color,
            textSize=self.size,
            physicsClientId=self.client,
            **kwargs,
        )

    def clear(self) -> None:
        """Remove the text (no-op when nothing is shown)."""
        if self.item >= 0:
            pb.removeUserDebugItem(self.item, physicsClientId=self.client)
            self.item = -1


class DebugLine:
    """A line segment drawn in the GUI (e.g. a bar), replaced on each show.

    Args:
        client: The physics client to draw in.
        color: RGB in [0, 1].
        width: PyBullet's line width [px].
    """

    def __init__(
        self, client: int, *, color: tuple[float, float, float] = (0.0, 0.0, 0.0), width: float = 4
    ) -> None:
        self.client = int(client)
        self.color = list(color)
        self.width = float(width)
        self.item = -1

    def show(self, start: tuple[float, float, float], end: tuple[float, float, float]) -> None:
        """Draw the segment from ``start`` to ``end`` [m] in place of the previous one."""
        kwargs = {"replaceItemUniqueId": self.item} if self.item >= 0 else {}
        self.item = pb.addUserDebugLine(
            list(start),
            list(end),
            lineColorRGB=self.color,
            lineWidth=self.width,
            physicsClientId=self.client,
            **kwargs,
        )

    def clear(self) -> None:
        """Remove the line (no-op when nothing is shown)."""
        if self.item >= 0:
            pb.removeUserDebugItem(self.item, physicsClientId=self.client)
            self.item = -1


class Pacer:
    """Keeps a loop of period ``dt`` in step with the wall clock (for people, not simulations).

    Args:
        dt: Loop period [s].
    """

    def __init__(self, dt: float) -> None:
        self.dt = float(dt)
        self.start = time.perf_counter()

    def wait(self, steps: int) -> None:
        """Sleep until ``steps`` periods have passed since construction (no-op when late)."""
        delay = self.start + steps * self.dt - time.perf_counter()
        if delay > 0:
            time.sleep(delay)

    def achieved_hz(self, steps: int) -> float:
        """Steps per wall-clock second since construction [1/s] (NaN before any time passed)."""
        elapsed = time.perf_counter() - self.start
        return steps / elapsed if elapsed > 0 else float("nan")

    @property
    def target_hz(self) -> float:
        """The rate asked for, ``1 / dt`` [1/s]."""
        return 1.0 / self.dt


__all__ = [
    "GUI_METHOD",
    "KEY_DOWN_ARROW",
    "KEY_ESCAPE",
    "KEY_F1",
    "KEY_IS_DOWN",
    "KEY_LEFT_ARROW",
    "KEY_PAGE_DOWN",
    "KEY_PAGE_UP",
    "KEY_RETURN",
    "KEY_RIGHT_ARROW",
    "KEY_SPACE",
    "KEY_UNMAPPED",
    "KEY_UP_ARROW",
    "KEY_WAS_RELEASED",
    "KEY_WAS_TRIGGERED",
    "DebugLine",
    "DebugText",
    "DebugText",
    "Pacer",
    "clear_debug_items",
    "connect",
    "connection_method",
    "disconnect",
    "is_connected",
    "keyboard_events",
    "keys_seen",
]
