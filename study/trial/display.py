"""What the participant sees in the window during a paced trial, and how fast it really ran.

:class:`TrialDisplay` writes on the screen of the seat camera (through
:class:`robot.view.ScreenAnchor`): the instruction of the trial ("Reach the
cup"), the time left, trial k of n (and "practice"), the keys, a countdown
before the first step, a message at the end that stays until the next trial,
and, when the protocol asks for it (``display.show_beta``), how much the robot
is helping as a bar. With a countdown, the trial's target is marked in the
scene from its start: an orange pointer down to it with its name on top, so
that the plain shapes on the table need no guessing ("which cylinder is the
cup?"). When the machine cannot
keep the control rate in real time (software rendering, a busy machine) the
experimenter's terminal (standard error) gets one line per trial; the
participant's window says nothing of it. The experimenter's camera key
(:data:`robot.view.FREE_CAMERA_KEY`) switches to a free camera and back.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

from robot.gui import (
    GUI_METHOD,
    DebugLine,
    DebugText,
    Pacer,
    clear_debug_items,
    connection_method,
    keys_seen,
)
from robot.scene import Scene
from robot.view import WINDOW, CameraToggle, ScreenAnchor, window_size
from study.trial.tasks import Task

KEYBOARD_KEYS = "arrows: move   e / q: up / down   space: grip   Return: stop"
"""The participant's keys on the keyboard, as the window shows them."""
JOYSTICK_KEYS = "left stick: move   right stick: up / down   A: grip   Start: stop"
"""The participant's controls on a gamepad, as the window shows them."""

SLOW_FRACTION = 0.95
"""A paced trial below this share of its control rate runs slower than real time."""
_SLOW_AFTER_S = 1.0
_REFRESH_S = 0.2

MARKER_COLOUR = (0.95, 0.4, 0.0)
"""Colour of the target's pointer and name (orange: none of the objects is)."""
MARKER_HEIGHT = 0.18
"""Length of the pointer above the target point [m]."""
MARKER_GAP = 0.03
"""Gap between the pointer's lower end and the target point [m]."""


def marker_line(
    target: tuple[float, float, float],
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The pointer down at ``target`` [m]: from its top, under the name, to just above it.

    One line and one text, no more: each debug item costs the GUI a round trip
    (0.3-0.5 s each on a busy machine with software rendering), paid before the
    trial's first step.
    """
    x, y, z = target
    return (x, y, z + MARKER_GAP + MARKER_HEIGHT), (x, y, z + MARKER_GAP)


def instruction(task: Task) -> str:
    """What the participant is asked to do in a trial of ``task``."""
    special = {"drawer": "Open the drawer", "glass": "Lift the glass"}
    return special.get(task.name, f"Reach the {task.name.replace('_', ' ')}")


@dataclass(frozen=True)
class DisplaySpec:
    """What the window shows around one paced trial.

    Attributes:
        trial: The trial's number in the session, from 1 (0: not shown).
        total: Trials in the session.
        practice: The trial is a practice trial.
        show_beta: Show how much the robot helps (beta) as a bar.
        countdown_s: Countdown in the window before the first step [s].
        keys: The participant's keys, shown at the bottom.
    """

    trial: int = 0
    total: int = 0
    practice: bool = False
    show_beta: bool = False
    countdown_s: float = 0.0
    keys: str = KEYBOARD_KEYS


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


class TrialDisplay:
    """The participant's screen during one paced trial (see the module docstring).

    Args:
        scene: The scene, in a GUI client.
        task: The trial's task.
        spec: What to show.
        say: Where the experimenter's warnings go (default: standard error).
    """

    def __init__(
        self,
        scene: Scene,
        task: Task,
        spec: DisplaySpec,
        say: Callable[[str], None] = _say,
    ) -> None:
        self.task, self.spec, self.say = task, spec, say
        client = scene.client
        self.client = client
        self.drawn = connection_method(client) == GUI_METHOD
        """Whether there is a window to draw in (a DIRECT client only counts down)."""
        if self.drawn:
            clear_debug_items(client)  # the previous trial's end message
        width, height = window_size(client) if self.drawn else WINDOW
        self.anchor = ScreenAnchor(scene.config.view, width, height)
        self.camera = CameraToggle(client, scene.config.view)
        ink = (0.05, 0.05, 0.1)
        self.title = DebugText(client, (0, 0, 0), color=ink, size=2.4)
        self.counter = DebugText(client, (0, 0, 0), color=ink, size=1.5)
        self.clock = DebugText(client, (0, 0, 0), color=ink, size=1.5)
        self.centre = DebugText(client, (0, 0, 0), color=(0.0, 0.25, 0.7), size=8.0)
        self.keys = DebugText(client, (0, 0, 0), color=(0.25, 0.25, 0.3), size=1.2)
        self.beta_label = DebugText(client, (0, 0, 0), color=ink, size=1.3)
        self.bar_back = DebugLine(client, color=(0.8, 0.8, 0.8), width=12)
        self.bar = DebugLine(client, color=(0.0, 0.45, 0.75), width=12)
        x, y, z = (float(v) for v in scene.target(task.name))
        self.target = (x, y, z)
        """The point the pointer marks [m] (the task's end-effector target)."""
        self.marker = DebugLine(client, color=MARKER_COLOUR, width=8)
        self.marker_label = DebugText(client, (0, 0, 0), color=MARKER_COLOUR, size=1.6)
        self.last = -1.0
        self.slow = False
        self.marked = False
        if self.drawn:
            self._draw_static()

    def _at(self, x: float, y: float) -> tuple[float, float, float]:
        return self.anchor.point(x, y)

    def _draw_static(self) -> None:
        self.title.show(instruction(self.task), self._at(-0.95, 0.84))
        parts = []
        if self.spec.total:
            parts.append(f"trial {self.spec.trial} of {self.spec.total}")
        if self.spec.practice:
            parts.append("practice")
        if parts:
            self.counter.show("   ".join(parts), self._at(0.45, 0.86))
        self.keys.show(self.spec.keys, self._at(-0.95, -0.93))
        if self.spec.show_beta:
            self.beta_label.show("robot's help", self._at(0.45, -0.80))

    def _draw_marker(self) -> None:
        """The target's pointer, once per trial, when the countdown starts.

        Only with a countdown (``sari session`` counts down 3 s by default): drawn
        with the rest of the screen or during the trial, its two debug items cost
        the GUI up to a second on a busy machine with software rendering, and a
        key held at the trial's start then went unread (tests/test_devices.py).
        """
        if self.marked or not self.drawn:
            return
        self.marked = True
        top, end = marker_line(self.target)
        self.marker.show(top, end)
        name = self.task.name.replace("_", " ")
        self.marker_label.show(name, (top[0], top[1], top[2] + 0.02))

    def countdown(self) -> None:
        """Count down in the window before the first step (nothing for a zero countdown)."""
        seconds = self.spec.countdown_s
        if seconds > 0:
            self._draw_marker()
        end = time.perf_counter() + seconds
        while seconds > 0 and (left := end - time.perf_counter()) > 0:
            if self.drawn:
                self.centre.show(f"{int(left) + 1}", self._at(-0.05, 0.1))
                self._poll_camera()
            time.sleep(min(0.1, left))
        if seconds > 0 and self.drawn:
            self.centre.show("Go!", self._at(-0.12, 0.1))

    def update(self, t: float, beta: float, steps: int, pacer: Pacer) -> None:
        """After a step: time left, beta, the rate achieved (refreshed 5 times a second).

        Args:
            t: Trial time [s].
            beta: The robot's share of the blend.
            steps: Steps run so far.
            pacer: The trial's pacer.
        """
        if not self.drawn:
            return
        self._poll_camera()
        if t - self.last < _REFRESH_S:
            return
        if self.last < 1.0 <= t:
            self.centre.clear()  # "Go!" has been read
        self.last = t
        left = max(0.0, self.task.timeout - t)
        self.clock.show(f"time left {left:4.0f} s", self._at(0.45, 0.76))
        if self.spec.show_beta:
            start, full = self._at(0.45, -0.86), self._at(0.92, -0.86)
            end = tuple(s + beta * (f - s) for s, f in zip(start, full, strict=True))
            tip = (end[0], end[1], end[2])
            self.bar.show(start, tip)
            self.bar_back.show(tip, full)
        rate = pacer.achieved_hz(steps)
        if t >= _SLOW_AFTER_S and rate < SLOW_FRACTION * pacer.target_hz:
            if not self.slow:  # to the experimenter only: the participant is not told
                self.say(
                    f"sari: warning: this {self.task.name} trial runs slower than real time "
                    f"({rate:.0f} of {pacer.target_hz:.0f} steps/s: the robot moves in slow "
                    "motion)"
                )
            self.slow = True

    def _poll_camera(self) -> None:
        self.camera.poll(keys_seen(self.client))
        self.camera.hold_seat()

    def finish(self, outcome: str) -> None:
        """The message at the end; it stays until the next trial's display."""
        if not self.drawn:
            return
        message = {
            "success": "Done, well done!",
            "timeout": "Time is up",
            "aborted": "Stopped",
        }.get(outcome, outcome)
        self.clock.clear()
        self.centre.show(message, self._at(-0.1 * len(message) / 4, 0.1))
        self.keys.show("please wait for the experimenter", self._at(-0.95, -0.93))


__all__ = [
    "JOYSTICK_KEYS",
    "KEYBOARD_KEYS",
    "SLOW_FRACTION",
    "DisplaySpec",
    "TrialDisplay",
    "instruction",
]
