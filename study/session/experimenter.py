"""The session hooks of a real participant: the experimenter decides at a terminal.

:class:`ExperimenterHooks` is what the runner calls around every trial of a
real participant's session. Before a trial it shows what comes next and asks
start, skip or stop; after it, shows the outcome and asks keep or redo (both
attempts are recorded); at the end it asks the survey. End of input means
"stop" before a trial, "keep" after one, and "not recorded" in the survey.

A skip is refused for the last trial of a phase that another phase requires
when no trial of it has run for this participant (on any day): a skipped trial
is not offered again, so the session could not go on.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import Any, NoReturn, TextIO

import numpy as np
import pandas as pd

from robot.scene import Scene
from robot.view import FREE_CAMERA_KEY
from study.protocol import Phase, Protocol, Survey
from study.run.session_hooks import Decision, SessionHooks, SessionStopped, TrialInfo
from study.session.console import Console
from study.trial.devices import JoystickDevice, KeyboardDevice
from study.trial.display import JOYSTICK_KEYS, KEYBOARD_KEYS, SLOW_FRACTION, DisplaySpec
from study.trial.tasks import Task
from study.trial.teleop import DeviceParticipant, InputDevice, Participant

ParticipantFactory = Callable[[Scene], Participant]
"""Makes the session's participant once the scene (and its window) exists."""


class _KeyboardParticipant(DeviceParticipant):
    """A person at the keyboard; keys hit between trials do not reach the next trial."""

    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Discard the key events PyBullet queued since the last trial.

        A Return typed into the window while the experimenter was at a prompt
        would otherwise abort the next trial at its first step.
        """
        self.device.read()


_HELP = {
    "keyboard": (
        "Keyboard, in the PyBullet window (keys reach it only while it has the focus): "
        "arrows move the hand in the table plane, e/q up and down, space is the gripper, "
        "Return stops the trial (not Esc: it closes the window)."
        f" For the experimenter: {chr(FREE_CAMERA_KEY)!r} in the window switches to a free "
        "camera (mouse, panels) and back to the participant's seat."
    ),
    "joystick": (
        "Gamepad: left stick moves the hand in the table plane, right stick up and down, "
        "A is the gripper, Start stops the trial."
        f" For the experimenter: {chr(FREE_CAMERA_KEY)!r} in the window switches to a free "
        "camera (mouse, panels) and back to the participant's seat."
    ),
}

_BEFORE = {"": "start", "start": "start", "s": "skip", "skip": "skip", "q": "stop", "stop": "stop"}
_AFTER = {"": "keep", "k": "keep", "keep": "keep", "r": "redo", "redo": "redo"}


class ExperimenterHooks(SessionHooks):
    """Session hooks that ask the experimenter at a terminal (see the module docstring).

    Args:
        protocol: The protocol being run (for trial counts and phase requirements).
        input_kind: ``keyboard`` or ``joystick``: what the participant uses.
        console_in: Where the experimenter's answers come from, one per line.
        console_out: Where the prompts go.
        ran: Phases in which a trial of this participant has run already
            (recorded on an earlier day).
        gui: Open the PyBullet window.
        paced: Pace trials to the wall clock and show task, time and beta.
        countdown: Wait between "start" and the trial (to reach the device) [s].
        make_participant: Makes the participant from the scene (default: a
            :class:`DeviceParticipant` at the ``input_kind`` device).
        joystick: The gamepad, opened already, for ``input_kind`` joystick.
    """

    def __init__(
        self,
        protocol: Protocol,
        input_kind: str,
        console_in: TextIO,
        console_out: TextIO,
        *,
        ran: set[str] | None = None,
        gui: bool = True,
        paced: bool = True,
        countdown: float = 0.0,
        make_participant: ParticipantFactory | None = None,
        joystick: InputDevice | None = None,
    ) -> None:
        self.protocol = protocol
        self.input_kind = input_kind
        self.gui, self.paced = gui, paced
        self.countdown = countdown
        self.console = Console(console_in, console_out)
        self.ran = set(ran or ())
        self.stopped_at: str | None = None
        """Trial id (or ``survey``) at which the experimenter stopped, if they did."""
        self._make = make_participant
        self._device: InputDevice | None = joystick
        self._scene: Scene | None = None
        self._offsets: dict[str, int] = {}
        offset = 0
        for phase in protocol.phases:
            self._offsets[phase.name] = offset
            offset += phase.trials
        self._required = {req for phase in protocol.phases for req in phase.requires}

    def participant(self, scene: Scene) -> Participant:
        """The person at the device, read through ``scene``'s window for the keyboard."""
        self._scene = scene
        self.console.say(_HELP.get(self.input_kind, ""))
        if self._make is not None:
            return self._make(scene)
        if self.input_kind == "keyboard":
            device = KeyboardDevice(scene.client)
            self._device = device
            return _KeyboardParticipant(device)
        if self._device is None:
            self._device = JoystickDevice()
        return DeviceParticipant(self._device)

    def close(self) -> None:
        """Close the input device (idempotent)."""
        if self._device is not None:
            self._device.close()

    def _describe(self, info: TrialInfo) -> str:
        names = [phase.name for phase in self.protocol.phases]
        overall = self._offsets.get(info.phase, 0) + info.index + 1
        attempt = f"attempt {info.attempt + 1}" + (" (redo)" if info.attempt else "")
        return (
            f"\n--- {info.participant} | phase {info.phase} ({names.index(info.phase) + 1} of "
            f"{len(names)}) | trial {info.index + 1} of {info.total} | "
            f"{overall} of {self.protocol.trials_per_participant} in the session ---\n"
            f"    task {info.task} | condition {info.condition} | {attempt}   [{info.trial_id}]"
        )

    def _skip_refused(self, info: TrialInfo) -> str | None:
        """Why this trial may not be skipped: it is the last chance for a required phase."""
        last = info.index == info.total - 1
        if not last or info.phase in self.ran or info.phase not in self._required:
            return None
        needs = [p.name for p in self.protocol.phases if info.phase in p.requires]
        return (
            f"  cannot skip: no trial of phase {info.phase!r} has run for {info.participant}, "
            f"and {', '.join(map(repr, needs))} requires one; a skipped trial is not offered "
            "again, so the session could not go on. Start it, or stop (q) and resume later."
        )

    def display(self, info: TrialInfo, phase: Phase) -> DisplaySpec:
        """The participant's window: trial k of n in the session, the countdown, the keys."""
        return DisplaySpec(
            trial=self._offsets.get(info.phase, 0) + info.index + 1,
            total=self.protocol.trials_per_participant,
            practice=phase.practice,
            show_beta=self.protocol.display.show_beta,
            countdown_s=self.countdown,
            keys=JOYSTICK_KEYS if self.input_kind == "joystick" else KEYBOARD_KEYS,
        )

    def before(self, info: TrialInfo) -> Decision:
        """Show what comes next and ask: start, skip or stop (end of input: stop)."""
        self.console.say(self._describe(info))
        while True:
            choice = self.console.choose(
                "  [Enter] start   s skip   q stop",
                _BEFORE,
                "press Enter to start, s to skip, q to stop",
            )
            if choice is None:
                self.console.say("  end of input: stopping the session")
                self.stopped_at = info.trial_id
                return "stop"
            if choice == "start":
                self._get_ready()
                return "start"
            if choice == "skip":
                refused = self._skip_refused(info)
                if refused is None:
                    self.console.say(f"  skipped {info.trial_id}")
                    return "skip"
                self.console.say(refused)
                continue
            self.stopped_at = info.trial_id
            return "stop"

    def _get_ready(self) -> None:
        if self.countdown > 0 and self.paced:
            # the window counts down on the start pose (study.trial.display)
            self.console.say(f"  starting in {self.countdown:g} s (countdown in the window)")
        elif self.countdown > 0:
            self.console.say(f"  starting in {self.countdown:g} s")
            time.sleep(self.countdown)
        self.console.say("  running")

    def after(self, info: TrialInfo, row: Mapping[str, Any]) -> bool:
        """Show the trial's outcome and ask: keep, or redo (end of input: keep)."""
        self.ran.add(info.phase)
        self.console.say(_outcome(info, row))
        choice = self.console.choose(
            "  [Enter] keep   r redo (both attempts are kept)",
            _AFTER,
            "press Enter to keep, r to redo",
        )
        return choice == "redo"

    def survey(self, participant: str, survey: Survey) -> pd.DataFrame:
        """Ask every item in the terminal; confirm, then return the answers for the store.

        Raises:
            SessionStopped: At the end of input; no answer is recorded then.
        """
        rows = self.console.survey(participant, survey)
        if rows is None:
            self._stop_survey(participant)
        self.console.say("  survey recorded")
        frame = pd.DataFrame(rows)
        frame["synthetic"] = False
        return frame

    def _stop_survey(self, participant: str) -> NoReturn:
        self.console.say("  end of input: the survey is not recorded")
        self.stopped_at = "survey"
        raise SessionStopped(
            f"the survey of {participant} was not finished; resume the session to ask it again"
        )


def _outcome(info: TrialInfo, row: Mapping[str, Any]) -> str:
    """One line for the experimenter: outcome, duration, input time, mean beta."""

    def number(key: str) -> float:
        value = row.get(key)
        return float(value) if isinstance(value, int | float) else float("nan")

    line = (
        f"  {row.get('outcome')} after {number('duration_s'):.2f} s (input "
        f"{number('input_time_s'):.2f} s, mean beta {number('mean_beta'):.2f})   "
        f"[{info.trial_id}]"
    )
    achieved, dt = number("achieved_hz"), number("dt")
    if achieved == achieved and dt > 0 and achieved < SLOW_FRACTION / dt:
        line += (
            f"\n  warning: this trial ran slower than real time ({achieved:.0f} of "
            f"{1 / dt:.0f} control steps/s): the participant saw the robot in slow motion"
        )
    return line
