"""The session of one real participant: refusals, the run folder, the run, how it ended.

:func:`run_session` (``sari session``) checks the protocol, pseudonym, input
and options before anything is made, opens the run folder by the rules of
:mod:`study.session.run_folder`, and runs the participant's phases through the
runner with :class:`study.session.experimenter.ExperimenterHooks`. However the session
ends (complete, stopped by the experimenter or by the end of input, or on an
error), the store is finalized and the terminal says where the data is and,
for a stopped session, the command that continues it.
"""

from __future__ import annotations

import shlex
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from study.errors import UsageError
from study.protocol import INPUTS, Protocol, RealSpec, load_protocol
from study.run.finished import mark_finished
from study.run.runner import run_participant
from study.run.session_hooks import PhaseOrderError, SessionStopped
from study.session.experimenter import ExperimenterHooks, ParticipantFactory
from study.session.quiet import native_output_to_log
from study.session.run_folder import check_pseudonym, open_store, participant_index, ran_phases
from study.store import RunStore
from study.trial.devices import JoystickDevice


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
    kind = input_kind or _real(loaded).input
    index = _check_request(
        loaded, participant, kind, gui or make_participant is not None, countdown
    )
    folder = Path(out) if out is not None else Path("runs") / loaded.study
    joystick = JoystickDevice() if kind == "joystick" and make_participant is None else None
    try:
        store, recorded_train = open_store(loaded, folder, participant, kind, resume, train)
    except BaseException:
        if joystick is not None:
            joystick.close()
        raise
    with native_output_to_log(gui and stdout is None) as log:
        console_out = stdout or sys.stdout  # inside: the terminal, PyBullet's C output aside
        if log is not None:
            console_out.write(f"(PyBullet's own messages go to {log})\n")
        hooks = ExperimenterHooks(
            loaded,
            kind,
            stdin or sys.stdin,
            console_out,
            ran=ran_phases(store, participant),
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
            if complete:
                mark_finished(folder, len(store.done()))
            trials = sum(1 for p, _ in store.done() if p == participant)
            _report(console_out, loaded, folder, participant, kind, complete, resumable, store)
    return SessionResult(folder, participant, index, complete, hooks.stopped_at, trials)


def _real(protocol: Protocol) -> RealSpec:
    """The protocol's real participants.

    Raises:
        UsageError: For a protocol of simulated participants.
    """
    real = protocol.participants.real
    if real is None:
        raise UsageError(
            f"{protocol.source} has simulated participants: run them with `sari run`; "
            "`sari session` is for real participants (participants.real)"
        )
    return real


def _check_request(
    protocol: Protocol, participant: str, kind: str, has_keys: bool, countdown: float
) -> int:
    """The participant's index in the protocol, once the session's request is checked.

    Args:
        protocol: The protocol, with real participants.
        participant: The pseudonym.
        kind: The input device.
        has_keys: Whether keyboard input has keys to read: the GUI's window is
            open, or the participant is made otherwise (e.g. replayed).
        countdown: Wait between "start" and the trial [s].

    Raises:
        UsageError: For an unknown input, a malformed or unknown pseudonym, keyboard
            input without the GUI, or a negative countdown.
    """
    if kind not in INPUTS:
        raise UsageError(f"unknown input {kind!r} (choices: {', '.join(INPUTS)})")
    check_pseudonym(participant, kind)
    index = participant_index(protocol, participant)
    if kind == "keyboard" and not has_keys:
        raise UsageError("keyboard input reads keys from the PyBullet window: it needs the GUI")
    if countdown < 0:
        raise UsageError(f"countdown must be >= 0 s, got {countdown}")
    return index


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
