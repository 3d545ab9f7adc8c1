"""Study sessions with real participants: a person at a device, the experimenter at a terminal.

:func:`run_session` (``sari session``) runs one real participant through a
protocol's phases with the PyBullet window open and every trial paced to the
wall clock. Before each trial the experimenter sees in the terminal what comes
next (participant, phase, trial k of n, task, condition, attempt) and starts
it, skips it, or stops the session; after it, sees the outcome and keeps it or
redoes the trial (both attempts are recorded). In the window the participant
sees the task, the time and beta, and the stop key (Return on the keyboard,
Start on a gamepad) aborts the trial, which is recorded with outcome
``aborted``. At the end the survey is asked item by item in the terminal.

The experimenter's answers are read line by line from a text stream (standard
input by default) and the prompts written to another, so a session can be
scripted. End of input always means "stop": nothing further is run or
recorded, and what is recorded stays.

Run folders: several real participants may share one run folder, one session
each; a session stopped on one day is continued on another with ``resume``
(recorded trials are not asked about again). A participant who already has
recorded data is only continued when ``resume`` is asked for, and ``resume``
for a participant with nothing recorded is refused, so a mistyped pseudonym
neither overwrites nor silently starts a second session.

Participant index: the runner seeds a participant's streams and picks its row
of the Latin square from its index, which for a real participant is its
position in ``participants.real.ids`` when the protocol lists ids, and
otherwise ``int(sha256(pseudonym)) % 10_000`` (stable across days and
machines, but rows are then effectively random: list the ids to
counterbalance exactly).
"""

from __future__ import annotations

import hashlib
import json
import re
import shlex
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn, TextIO

import numpy as np
import pandas as pd
from pydantic import ValidationError

from robot.scene import Scene
from study.errors import UsageError
from study.protocol import (
    INPUTS,
    Protocol,
    RealSpec,
    Survey,
    load_protocol,
    protocol_sha256,
)
from study.run.hooks import (
    Decision,
    PhaseOrderError,
    SessionHooks,
    SessionStopped,
    TrialInfo,
)
from study.run.runner import run_participant
from study.store import META, RunStore
from study.trial.devices import JoystickDevice, KeyboardDevice
from study.trial.participants import DeviceParticipant
from study.trial.tasks import Task
from study.trial.teleop import InputDevice, Participant

HASHED_INDICES = 10_000
"""Unlisted pseudonyms get an index in ``range(HASHED_INDICES)`` from their sha256."""

ParticipantFactory = Callable[[Scene], Participant]
"""Makes the session's participant once the scene (and its window) exists."""

_INTEGER = re.compile(r"[+-]?[0-9]+")


def participant_index(protocol: Protocol, pseudonym: str) -> int:
    """The runner's index of a real participant (see the module docstring).

    Raises:
        UsageError: If the protocol lists ids and ``pseudonym`` is not one of them.
    """
    real = protocol.participants.real
    ids = list(real.ids) if real is not None else []
    if ids:
        if pseudonym not in ids:
            raise UsageError(
                f"participant {pseudonym!r} is not in {protocol.source}: "
                f"participants.real.ids (listed: {', '.join(ids)})"
            )
        return ids.index(pseudonym)
    digest = hashlib.sha256(pseudonym.encode("utf-8")).hexdigest()
    return int(digest, 16) % HASHED_INDICES


class _Console:
    """Prompts to one text stream, the experimenter's answers from another."""

    def __init__(self, stdin: TextIO, stdout: TextIO) -> None:
        self.stdin, self.stdout = stdin, stdout

    def say(self, text: str) -> None:
        print(text, file=self.stdout, flush=True)

    def ask(self, prompt: str) -> str | None:
        """The next answer, stripped, or None at the end of input."""
        self.say(prompt)
        line = self.stdin.readline()
        return None if line == "" else line.strip()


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
    ),
    "joystick": (
        "Gamepad: left stick moves the hand in the table plane, right stick up and down, "
        "A is the gripper, Start stops the trial."
    ),
}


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
        self.console = _Console(console_in, console_out)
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

    def before(self, info: TrialInfo) -> Decision:
        """Show what comes next and ask: start, skip or stop (end of input: stop)."""
        self.console.say(self._describe(info))
        while True:
            answer = self.console.ask("  [Enter] start   s skip   q stop")
            if answer is None:
                self.console.say("  end of input: stopping the session")
                self.stopped_at = info.trial_id
                return "stop"
            choice = answer.lower()
            if choice in ("", "start"):
                self._get_ready()
                return "start"
            if choice in ("s", "skip"):
                refused = self._skip_refused(info)
                if refused is None:
                    self.console.say(f"  skipped {info.trial_id}")
                    return "skip"
                self.console.say(refused)
                continue
            if choice in ("q", "stop"):
                self.stopped_at = info.trial_id
                return "stop"
            self.console.say(
                f"  unknown answer {answer!r}: press Enter to start, s to skip, q to stop"
            )

    def _get_ready(self) -> None:
        if self.countdown > 0:
            if self._scene is not None:
                self._scene.reset()  # the participant sees the start pose while getting ready
            self.console.say(f"  starting in {self.countdown:g} s")
            time.sleep(self.countdown)
        self.console.say("  running")

    def after(self, info: TrialInfo, row: Mapping[str, Any]) -> bool:
        """Show the trial's outcome and ask: keep, or redo (end of input: keep)."""
        self.ran.add(info.phase)
        self.console.say(_outcome(info, row))
        while True:
            answer = self.console.ask("  [Enter] keep   r redo (both attempts are kept)")
            if answer is None:
                return False
            choice = answer.lower()
            if choice in ("", "k", "keep"):
                return False
            if choice in ("r", "redo"):
                return True
            self.console.say(f"  unknown answer {answer!r}: press Enter to keep, r to redo")

    def survey(self, participant: str, survey: Survey) -> pd.DataFrame:
        """Ask every item in the terminal; confirm, then return the answers for the store.

        Raises:
            SessionStopped: At the end of input; no answer is recorded then.
        """
        span = f"a whole number from {survey.low} to {survey.high}"
        self.console.say(f"\nSurvey of {participant}: {survey.items} items, each {span}.")
        while True:
            rows = []
            for scale, n in survey.scales.items():
                for i in range(n):
                    item = f"{scale}_{i + 1}"
                    value = self._item(
                        participant, f"{item} ({scale}, item {i + 1} of {n})", survey
                    )
                    rows.append({"scale": scale, "item": item, "value": float(value)})
            summary = ", ".join(f"{row['item']}={row['value']:g}" for row in rows)
            self.console.say(f"  answers: {summary}")
            answer = self._confirm()
            if answer is None:
                self._stop_survey(participant)
            if answer:
                break
        self.console.say("  survey recorded")
        frame = pd.DataFrame(rows)
        frame["synthetic"] = False
        return frame

    def _confirm(self) -> bool | None:
        """Record the survey (True), ask it again (False), or the end of input (None)."""
        while True:
            answer = self.console.ask("  [Enter] record   r ask again")
            if answer is None:
                return None
            if answer.lower() in ("", "record"):
                return True
            if answer.lower() in ("r", "again"):
                return False
            self.console.say(f"  unknown answer {answer!r}: press Enter to record, r to ask again")

    def _item(self, participant: str, label: str, survey: Survey) -> int:
        while True:
            answer = self.console.ask(f"  {label} [{survey.low}-{survey.high}]")
            if answer is None:
                self._stop_survey(participant)
            if _INTEGER.fullmatch(answer) and survey.low <= int(answer) <= survey.high:
                return int(answer)
            self.console.say(
                f"  {answer!r} is not a whole number from {survey.low} to {survey.high}; "
                "answer again"
            )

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

    return (
        f"  {row.get('outcome')} after {number('duration_s'):.2f} s (input "
        f"{number('input_time_s'):.2f} s, mean beta {number('mean_beta'):.2f})   "
        f"[{info.trial_id}]"
    )


@dataclass(frozen=True)
class SessionResult:
    """How a session ended.

    Attributes:
        folder: The run folder.
        participant: The participant's pseudonym.
        index: The participant's index (see :func:`participant_index`).
        complete: Every trial is recorded, and the survey if there is one.
        stopped_at: Trial id (or ``survey``) at which the experimenter stopped.
        trials: Trials recorded for this participant (attempts and skips included).
    """

    folder: Path
    participant: str
    index: int
    complete: bool
    stopped_at: str | None
    trials: int


def _check_pseudonym(participant: str, input_kind: str) -> None:
    try:
        RealSpec.model_validate({"input": input_kind, "ids": [participant]})
    except ValidationError:
        raise UsageError(
            f"participant {participant!r} is not a pseudonym: expected 1-3 capital letters "
            "and 2-4 digits, like P07 (never a name)"
        ) from None


def _normalized(train: Mapping[str, Any] | None) -> dict[str, Any]:
    return dict(json.loads(json.dumps(dict(train or {}))))


def _open_store(
    protocol: Protocol,
    folder: Path,
    participant: str,
    input_kind: str,
    resume: bool,
    train: Mapping[str, Any] | None,
) -> tuple[RunStore, dict[str, Any]]:
    """The run store for this session and the training overrides it uses."""
    sha = protocol_sha256(protocol)
    if not (folder / META).exists():
        if resume:
            raise UsageError(f"nothing to resume: {folder} holds no run (leave out --resume)")
        meta = {
            "protocol": protocol.model_dump(mode="json"),
            "seed": protocol.seed,
            "participants": 1,
            "session": {"participant": participant, "input": input_kind},
            "train": _normalized(train),
        }
        return RunStore.create(folder, meta, sha), _normalized(train)
    store = RunStore.open(folder, expected_sha=sha)
    recorded = _normalized(store.meta.get("train"))
    if train is not None and _normalized(train) != recorded:
        raise UsageError(
            f"{folder} was recorded with training overrides {recorded}, not {_normalized(train)}"
        )
    has_data = any(p == participant for p, _ in store.done()) or participant in store.surveyed()
    if has_data and not resume:
        raise UsageError(
            f"{participant} already has recorded data in {folder}: add --resume to continue "
            "their session (or check the pseudonym)"
        )
    if resume and not has_data:
        known = sorted({p for p, _ in store.done()} | store.surveyed())
        raise UsageError(
            f"nothing to resume for {participant} in {folder} (recorded participants: "
            f"{', '.join(known) or 'none'}); check the pseudonym, or leave out --resume"
        )
    return store, recorded


def _ran_phases(store: RunStore, participant: str) -> set[str]:
    trials = store.trials()
    if not len(trials):
        return set()
    mine = trials[(trials["participant"] == participant) & (trials["outcome"] != "skipped")]
    return {str(phase) for phase in mine["phase"]}


def run_session(
    protocol: str | Path | Protocol,
    participant: str,
    *,
    input_kind: str | None = None,
    out: str | Path | None = None,
    resume: bool = False,
    train: Mapping[str, Any] | None = None,
    stdin: TextIO | None = None,
    stdout: TextIO | None = None,
    gui: bool = True,
    paced: bool = True,
    countdown: float = 0.0,
    make_participant: ParticipantFactory | None = None,
) -> SessionResult:
    """Run (or continue) one real participant's session, recording every trial as it ends.

    Args:
        protocol: A protocol file (or a loaded protocol) with real participants.
        participant: The pseudonym, e.g. ``P07``; one of the protocol's ids if it lists any.
        input_kind: ``keyboard`` or ``joystick`` (default: the protocol's).
        out: The run folder (default ``runs/<study>``); it may hold other
            participants' sessions of the same protocol.
        resume: Continue this participant's stopped session in ``out``.
        train: Learner config overrides (as :func:`study.run.runner.run_participant`;
            for tests); recorded with a new run, and a resumed run must match.
        stdin: The experimenter's answers, one per line (default: ``sys.stdin``).
        stdout: Where prompts and outcomes go (default: ``sys.stdout``).
        gui: Open the PyBullet window (the keyboard needs it).
        paced: Pace trials to the wall clock.
        countdown: Wait between "start" and the trial [s].
        make_participant: Makes the participant from the scene instead of the
            ``input_kind`` device (e.g. a replayed log).

    Returns:
        How the session ended; a stop by the experimenter or the end of input
        is not an error.

    Raises:
        UsageError: For a protocol with simulated participants, an unknown or
            malformed pseudonym or input, keyboard input without the GUI, or a
            ``resume`` that does not match what ``out`` holds.
        RecordingError: If ``out`` holds a run of another protocol.
        PhaseOrderError: If a phase cannot start because every trial of a phase
            it requires was skipped.
        DeviceError: If the input device is missing or fails.
    """
    loaded = protocol if isinstance(protocol, Protocol) else load_protocol(protocol)
    real = loaded.participants.real
    if real is None:
        raise UsageError(
            f"{loaded.source} has simulated participants: run them with `sari run`; "
            "`sari session` is for real participants (participants.real)"
        )
    kind = input_kind or real.input
    if kind not in INPUTS:
        raise UsageError(f"unknown input {kind!r} (choices: {', '.join(INPUTS)})")
    _check_pseudonym(participant, kind)
    index = participant_index(loaded, participant)
    if kind == "keyboard" and not gui and make_participant is None:
        raise UsageError("keyboard input reads keys from the PyBullet window: it needs the GUI")
    if countdown < 0:
        raise UsageError(f"countdown must be >= 0 s, got {countdown}")
    folder = Path(out) if out is not None else Path("runs") / loaded.study
    console_out = stdout or sys.stdout
    joystick = JoystickDevice() if kind == "joystick" and make_participant is None else None
    try:
        store, recorded_train = _open_store(loaded, folder, participant, kind, resume, train)
    except BaseException:
        if joystick is not None:
            joystick.close()
        raise
    hooks = ExperimenterHooks(
        loaded,
        kind,
        stdin or sys.stdin,
        console_out,
        ran=_ran_phases(store, participant),
        gui=gui,
        paced=paced,
        countdown=countdown,
        make_participant=make_participant,
        joystick=joystick,
    )
    complete, resumable = False, True
    try:
        run_participant(
            loaded,
            index,
            store,
            int(store.meta["seed"]),
            train=recorded_train,
            participant=participant,
            hooks=hooks,
        )
        complete = True
    except SessionStopped:
        pass
    except PhaseOrderError as exc:
        resumable = False
        raise PhaseOrderError(
            f"{exc}. The skipped trials stand as recorded in {folder}, so this session of "
            f"{participant} cannot go on"
        ) from None
    finally:
        hooks.close()
        store.finalize()
        trials = sum(1 for p, _ in store.done() if p == participant)
        _report(console_out, loaded, folder, participant, kind, complete, resumable, store)
    return SessionResult(folder, participant, index, complete, hooks.stopped_at, trials)


def _report(
    out: TextIO,
    protocol: Protocol,
    folder: Path,
    participant: str,
    kind: str,
    complete: bool,
    resumable: bool,
    store: RunStore,
) -> None:
    """Where the data is and, for a session that did not end, how to continue it."""

    def say(text: str) -> None:
        print(text, file=out, flush=True)

    trials = sum(1 for p, _ in store.done() if p == participant)
    surveyed = participant in store.surveyed()
    state = "complete" if complete else "stopped"
    survey = "survey recorded" if surveyed else "no survey"
    say(f"\nsession of {participant} {state}: {trials} trial(s) recorded, {survey}")
    say(f"data: {folder} (trials.parquet, steps/{participant}.parquet, survey.parquet)")
    if complete or not resumable:
        return
    command = [
        "sari",
        "session",
        protocol.source,
        "--participant",
        participant,
        "--input",
        kind,
        "--out",
        str(folder),
    ]
    if trials or surveyed:
        command.append("--resume")
    say(f"to continue: {shlex.join(command)}")
