"""Words for a run's tasks and trials: the task sentence of an episode, the replay command."""

from __future__ import annotations

import shlex
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType

SKILL_SENTENCES: Mapping[str, str] = MappingProxyType(
    {"drawer": "Open the drawer", "glass": "Lift the glass"}
)
"""The sentence of each skill; every other task is a place to reach."""


def task_sentence(task: str) -> str:
    """The instruction a person gets for ``task``: ``"Reach the cup"``, ``"Open the drawer"``.

    Args:
        task: A task name of the recording (``soup_can`` reads as "soup can").
    """
    name = str(task).strip()
    return SKILL_SENTENCES.get(name, f"Reach the {name.replace('_', ' ')}")


def replay_command(run: str | Path, participant: str, trial_id: str, gif: bool = True) -> str:
    """The shell command that shows one recorded trial (``sari replay``).

    Args:
        run: The run folder, as the reader should type it.
        participant: The trial's participant pseudonym.
        trial_id: The trial's id within the participant (``learn-004``).
        gif: Write a GIF named after the trial (else open the window).

    Returns:
        The command line, quoted for a POSIX shell.
    """
    words = ["sari", "replay", str(run), "--participant", participant, "--trial", trial_id]
    words += ["--gif", f"{participant}-{trial_id}.gif"] if gif else ["--gui"]
    return shlex.join(words)
