"""The command line's shared options and the check of every number given on it.

:func:`check_numbers` runs before any command: each number must be finite and,
where the bounds table (:data:`study.protocol.bounds.BOUNDS`) has its row, inside
it (a flag that sets a protocol value uses that value's row: ``sari trial
--sigma`` is ``participants.simulated.sigma``); an unusual value is warned on.
Only :mod:`argparse` and the study's errors load with this module; the table
loads when the check runs.
"""

from __future__ import annotations

import argparse
import sys

from study.errors import UsageError

DEFAULT_WORKERS = 2
"""Worker processes of every command that takes ``--workers``."""

_ROWS = {
    "workers": "--workers",
    "seed": "seed",
    "participants": "--participants",
    "fps": "--fps",
    "countdown": "--countdown",
    "hold": "--hold",
    "rate": "--rate",
    "sigma": "participants.simulated.sigma",
    "deadband": "participants.simulated.deadband",
    "delay": "participants.simulated.delay",
    "max_speed": "interface.max_speed",
    "studies": "--studies",
    "max_studies": "--studies",
    "seeds": "--seeds",
    "trials": "--trials",
    "width": "--width",
    "height": "--height",
    "trials_per_task": "phases[].trials_per_task",
    "recovery": "--recovery",
}
"""Argument (dest) -> its row of the bounds table; other numbers are only checked finite."""


def check_numbers(args: argparse.Namespace) -> None:
    """Refuse a number that cannot be meant, warn on an unusual one (see the module docstring).

    Raises:
        UsageError: ``--flag: reason`` naming the bound and its unit.
    """
    from study.protocol.plausible import check_flag

    for dest, value in vars(args).items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            continue
        flag = "--" + dest.replace("_", "-") if len(dest) > 1 else "-" + dest
        warning = check_flag(flag, value, _ROWS.get(dest))
        if warning:
            print(f"sari: warning: {warning}", file=sys.stderr)


def renamed(old: str, new: str, what: str) -> type[argparse.Action]:
    """An action that refuses a renamed flag with one line naming the new one."""

    class Renamed(argparse.Action):
        def __call__(self, *args: object, **kwargs: object) -> None:
            raise UsageError(f"{old} is now {new}: {what}")

    return Renamed


def workers_option(p: argparse.ArgumentParser, what: str = "worker processes") -> None:
    """Add ``--workers`` with the one default of every command (:data:`DEFAULT_WORKERS`)."""
    p.add_argument(
        "--workers", type=int, default=DEFAULT_WORKERS, help=f"{what} (default {DEFAULT_WORKERS})"
    )
