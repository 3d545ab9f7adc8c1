"""The ``sari`` command line: the parser, and errors of the harness as one line.

Each command's arguments are defined beside its handler in :mod:`study.commands`
(:class:`~study.commands.command_spec.Command`); this module registers them. Start-up
imports only :mod:`argparse`, the study's errors and those light modules;
everything a handler needs loads when it runs, so ``sari --help`` and ``sari
validate`` stay fast.

Every number given on the command line is checked before the command runs
(:func:`study.commands.flags.check_numbers`).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from study.commands.command_spec import Command
from study.commands.flags import check_numbers
from study.errors import StudyError

_ERROR_ROOTS = {
    "robot.errors": "RobotError",
    "assist.errors": "AssistError",
    "analysis.errors": "AnalysisError",
}


def _known(exc: BaseException) -> bool:
    """Whether ``exc`` is an error of the harness (robot, assist, study or analysis).

    A package's errors can only have been raised if that package was imported,
    so the roots are looked up among the modules already loaded.
    """
    if isinstance(exc, StudyError):
        return True
    roots = [getattr(sys.modules[m], n) for m, n in _ERROR_ROOTS.items() if m in sys.modules]
    return any(isinstance(exc, root) for root in roots)


def _commands() -> tuple[Command, ...]:
    """Every command, in the order ``sari --help`` lists them."""
    from study.commands import bench, calibrate, export, sim, studies, study, tune

    return (
        study.DEMO,
        sim.REACH,
        sim.RENDER,
        sim.TRIAL,
        study.VALIDATE,
        bench.EXPERIMENT,
        tune.TUNE,
        bench.BENCH,
        study.RUN,
        study.REPORT,
        studies.POWER,
        studies.SWEEP,
        study.RESUME,
        export.EXPORT,
        export.REPLAY,
        calibrate.CALIBRATE,
        study.SESSION,
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``sari`` (exposed for tests and docs)."""
    parser = argparse.ArgumentParser(
        prog="sari", description="Study harness for learned shared autonomy."
    )
    parser.add_argument("--version", action="version", version=f"sari {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in _commands():
        p = sub.add_parser(command.name, help=command.help)
        command.arguments(p)
        p.set_defaults(func=command.run)
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("sari-study")
    except PackageNotFoundError:
        return "unknown (not installed)"


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``sari``; errors of the harness become one line on stderr and exit status 2."""
    try:
        args = build_parser().parse_args(argv)
        check_numbers(args)
        code: int = args.func(args)
    except KeyboardInterrupt:
        print("sari: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if not _known(exc):
            raise
        print(f"sari: error: {exc}", file=sys.stderr)
        return 2
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
