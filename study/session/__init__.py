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

Inside: ``console`` (the experimenter's terminal: prompts, answers, survey
items), ``experimenter`` (:class:`ExperimenterHooks`, what the runner asks around each
trial), ``run_folder`` (pseudonym, :func:`participant_index`, the rules for
opening a run folder and resuming) and ``loop`` (:func:`run_session`,
:class:`SessionResult`).
"""

from study.session.experimenter import ExperimenterHooks, ParticipantFactory
from study.session.loop import SessionResult, run_session
from study.session.run_folder import HASHED_INDICES, participant_index

__all__ = [
    "HASHED_INDICES",
    "ExperimenterHooks",
    "ParticipantFactory",
    "SessionResult",
    "participant_index",
    "run_session",
]
