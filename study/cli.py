"""The ``sari`` command line: the parser, and errors of the harness as one line.

Start-up imports only :mod:`argparse` and the study's errors; each command's
module (:mod:`study.commands`) and everything it needs load when it runs, so
``sari --help`` and ``sari validate`` stay fast.

Every number given on the command line is checked before the command runs
(:func:`study.commands.flags.check_numbers`).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from study.commands.flags import check_numbers, renamed, workers_option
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


def _batch_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--backend",
        choices=["process", "ray"],
        default="process",
        help="process: spawned processes here (default); ray: Ray tasks",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster to join (default: RAY_ADDRESS, else a local instance)",
    )
    p.add_argument(
        "--phases", default=None, help="comma-separated phases to run (default: all, in order)"
    )


def _studies_options(p: argparse.ArgumentParser, *, simulate: bool) -> None:
    """Options of the studies of studies (``power --simulate``, ``sweep``)."""
    if simulate:
        p.add_argument(
            "--simulate", metavar="PROTOCOL", default=None, help="simulate studies of PROTOCOL"
        )
        p.add_argument(
            "--n", default="4,6,8,10,12", help="participant numbers (default 4,6,8,10,12)"
        )
    else:
        p.add_argument("--n", type=int, required=True, help="participants of every study")
    p.add_argument(
        "--studies",
        type=int,
        default=None,
        help="studies per cell (default 96: a Wilson 95%% interval of P(supported) at most "
        "about +-0.1 wide on each side)",
    )
    p.add_argument(
        "--precision",
        type=float,
        default=None,
        help="instead of --studies: add studies in rounds of 10 to each point and n until "
        "every interval of P(supported) is at most +-PRECISION (half the Wilson 95%% "
        "interval's width), or --max-studies",
    )
    p.add_argument(
        "--max-studies",
        type=int,
        default=None,
        help="with --precision: the most studies per point and n (default 200)",
    )
    p.add_argument(
        "--training",
        choices=["fast", "paper"],
        default=None,
        help="learned-assistant training profile of every study (default fast)",
    )
    p.add_argument("--seed", type=int, default=None, help="base seed (default: the protocol's)")
    workers_option(p, "studies at once")
    p.add_argument(
        "--out", default=None, help="results folder (default runs/power-STUDY, runs/sweep-STUDY)"
    )
    p.add_argument(
        "--drop-recordings",
        action="store_true",
        help="delete each study's run folder once it is analysed",
    )
    p.add_argument("--backend", choices=["process", "ray"], default="process")
    p.add_argument("--address", default=None, help="Ray cluster to join (default: local)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``sari`` (exposed for tests and docs)."""
    parser = argparse.ArgumentParser(
        prog="sari", description="Study harness for learned shared autonomy."
    )
    parser.add_argument("--version", action="version", version=f"sari {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "demo", help="a short simulated study end to end (protocols/demo.yaml), then its report"
    )
    p.add_argument("--out", default="runs/demo", help="run folder (default: runs/demo)")
    workers_option(p)
    p.add_argument("--seed", type=int, default=None, help="run seed (default: the protocol's)")
    p.set_defaults(func="study:demo")

    p = sub.add_parser(
        "reach",
        help="scripted reach through the safety filter, down to the table's margin and held "
        "there; writes a picture with the margin drawn",
    )
    p.add_argument("--out", default="runs/reach", help="output folder (default: runs/reach)")
    p.set_defaults(func="sim:reach")

    p = sub.add_parser("render", help="render the scene headless to a PNG")
    p.add_argument("--out", default="scene.png", help="PNG path (default: scene.png)")
    p.add_argument("--top", action="store_true", help="top-down view")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.set_defaults(func="sim:render")

    p = sub.add_parser("trial", help="one trial of one task; prints its metrics")
    p.add_argument("--task", required=True, help="notepad, tape, soup_can, cup, drawer or glass")
    p.add_argument("--style", default="direct", help="simulated style: direct, arc or cautious")
    p.add_argument("--sigma", type=float, default=0.1, help="joystick noise [full deflection]")
    p.add_argument(
        "--deadband", type=float, default=0.05, help="joystick deadband [full deflection]"
    )
    p.add_argument("--delay", type=float, default=0.2, help="reaction delay [s]")
    p.add_argument(
        "--max-speed",
        type=float,
        default=0.15,
        help="hand speed at full deflection [m/s] (protocol: interface.max_speed; the "
        "participant's cruise deflection is participants.simulated.speed)",
    )
    p.add_argument(
        "--speed",
        nargs="?",
        action=renamed(
            "--speed",
            "--max-speed",
            "the hand's speed at full deflection [m/s] (protocol interface.max_speed), "
            "not participants.simulated.speed, which is a deflection in (0, 1]",
        ),
        help=argparse.SUPPRESS,
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--input", choices=["simulated", "keyboard", "joystick"], default="simulated")
    p.add_argument(
        "--gui", action="store_true", help="open the PyBullet window, paced to real time"
    )
    p.add_argument(
        "--countdown",
        type=float,
        default=3.0,
        help="with --gui and a person: countdown in the window before the trial [s]",
    )
    p.add_argument(
        "--hold", type=float, default=2.0, help="with --gui: keep the end message on screen [s]"
    )
    p.add_argument(
        "--gif", default=None, help="write an animated GIF of the trial (rendered headless)"
    )
    p.add_argument("--fps", type=float, default=10.0, help="GIF frames per second (> 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func="sim:trial")

    p = sub.add_parser(
        "validate",
        help="check a study protocol (YAML) with every check `sari run` makes, and summarize it",
    )
    p.add_argument("file", nargs="?", default=None, help="protocol file, e.g. protocols/paper.yaml")
    p.add_argument(
        "--bounds",
        action="store_true",
        help="print the table of plausible values with their units (Markdown) instead",
    )
    p.set_defaults(func="study:validate")

    p = sub.add_parser("experiment", help="the paper's simulations: recognition, return, new-tasks")
    p.add_argument("name", choices=["recognition", "return", "new-tasks"])
    p.add_argument(
        "--seeds", type=int, default=10, help="independent evaluation seeds (default 10)"
    )
    workers_option(p)
    p.add_argument(
        "--out", default="runs/experiments", help="folder for the JSON table and PNG figure"
    )
    p.add_argument(
        "--quick", action="store_true", help="fewer demonstrations and training steps (smoke runs)"
    )
    p.add_argument("--json", action="store_true", help="print the table as one JSON object")
    p.set_defaults(func="bench:experiment")

    p = sub.add_parser("tune", help="search a method's hyperparameters on the tuning seeds")
    p.add_argument("method", choices=["bayes", "dagger", "dropout", "sari"])
    p.add_argument("--trials", type=int, default=8, help="configurations tried (default 8)")
    p.add_argument("--seeds", type=int, default=3, help="tuning seeds used (default 3)")
    workers_option(p)
    p.add_argument("--out", default="runs/tune", help="folder for tune_METHOD.json")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func="tune:tune")

    p = sub.add_parser("bench", help="benchmarks (JSON with --json)")
    p.add_argument("what", choices=["safety", "sim", "step", "train", "study", "fit"])
    p.add_argument(
        "--participants",
        type=int,
        default=4,
        help="study: simulated participants of protocols/paper.yaml (default 4)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "-n",
        type=int,
        default=None,
        help="samples (safety), steps (sim), trials (step), interactions (train)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--fuzz",
        action="store_true",
        help="safety only: adversarial calls per family instead of the latency bench",
    )
    p.add_argument(
        "--profiles",
        default="paper,fast",
        help="study, fit: training profiles to compare, the reference first (default paper,fast)",
    )
    p.add_argument("--run", default=None, help="fit: the run folder whose recordings are fit")
    p.set_defaults(func="bench:bench")

    p = sub.add_parser("run", help="run a protocol's simulated participants into a run folder")
    p.add_argument("protocol", help="protocol file, e.g. protocols/smoke.yaml")
    p.add_argument("--participants", type=int, default=None, help="participants to run")
    workers_option(p)
    p.add_argument("--out", default=None, help="run folder (default runs/<study>)")
    p.add_argument(
        "--force", action="store_true", help="replace a run the folder already holds (deletes it)"
    )
    p.add_argument("--seed", type=int, default=None, help="run seed (default: the protocol's)")
    p.add_argument(
        "--training",
        choices=["fast", "paper"],
        default=None,
        help="learned-assistant training profile (default fast: warm-started refits)",
    )
    _batch_options(p)
    p.set_defaults(func="study:run")

    p = sub.add_parser("report", help="statistics and figures of a run: RUN/report/index.html")
    p.add_argument("folder", help="the run folder")
    p.add_argument(
        "--plan",
        default=None,
        help="re-analyse with the analysis plan of this YAML file (a protocol or its "
        "analysis: section); the report marks it as a deviation from the registered plan",
    )
    p.add_argument(
        "--twins",
        default=None,
        help="a run of the participants' calibrated twins (sari calibrate, then sari run): "
        "adds their effort next to the participants'",
    )
    p.set_defaults(func="study:report")

    p = sub.add_parser(
        "power",
        help="participants each hypothesis' decision rule needs for 80%% power, from a run "
        "(RUN) or from simulated studies (--simulate PROTOCOL)",
    )
    p.add_argument("folder", nargs="?", default=None, help="the run folder (without --simulate)")
    p.add_argument("--json", action="store_true", help="print JSON records")
    p.add_argument("--plan", default=None, help="another analysis plan's YAML file (a deviation)")
    _studies_options(p, simulate=True)
    p.set_defaults(func="studies:power")

    p = sub.add_parser(
        "sweep", help="P(verdict = supported) over a grid of protocol overrides (simulated)"
    )
    p.add_argument("protocol", help="protocol file, e.g. protocols/paper.yaml")
    p.add_argument(
        "--vary",
        action="append",
        metavar="KEY=V1,V2",
        help="a protocol override path (a bare name: participants.simulated.NAME) and its "
        "values; repeat for a grid; variation=fixed,varied,doubled,practice,fatigue sweeps "
        "named participant variants",
    )
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    _studies_options(p, simulate=False)
    p.set_defaults(func="studies:sweep")

    p = sub.add_parser("resume", help="continue a stopped run")
    p.add_argument("folder", help="the run folder")
    workers_option(p)
    _batch_options(p)
    p.set_defaults(func="study:resume")

    p = sub.add_parser("export", help="a run folder as a dataset (LeRobot v3.0 layout)")
    p.add_argument("run", help="the run folder")
    p.add_argument("--format", default="lerobot", help="dataset format (lerobot)")
    p.add_argument("--out", required=True, help="dataset folder to create")
    p.add_argument("--force", action="store_true", help="replace an existing dataset folder")
    p.add_argument("--video", action="store_true", help="also a rendered video per episode")
    p.set_defaults(func="export:export")

    p = sub.add_parser("replay", help="show a recorded trial again (GIF or window)")
    p.add_argument("run", help="the run folder")
    p.add_argument(
        "--trial",
        required=True,
        help="trial id, e.g. learn-004; in a run of several participants, theirs too: "
        "S02/learn-004 (or --participant S02)",
    )
    p.add_argument("--participant", default=None, help="pseudonym (when several have the id)")
    p.add_argument("--gif", default=None, help="write an annotated GIF here (headless)")
    p.add_argument("--gui", action="store_true", help="play it in the PyBullet window")
    p.add_argument("--fps", type=float, default=10.0, help="GIF pictures per second of trial")
    p.add_argument("--rate", type=float, default=1.0, help="--gui: times real time")
    p.add_argument(
        "--speed",
        nargs="?",
        action=renamed("--speed", "--rate", "the pace of the replay, times real time"),
        help=argparse.SUPPRESS,
    )
    p.set_defaults(func="export:replay")

    p = sub.add_parser(
        "calibrate",
        help="fit simulated participants to a run's recorded ones (or --recovery N)",
    )
    p.add_argument("run", nargs="?", default=None, help="the run folder")
    p.add_argument("--participant", default=None, help="one pseudonym (default: every one)")
    p.add_argument("--out", required=True, help="calibration file (--participant), else a folder")
    p.add_argument("--seed", type=int, default=0, help="seed of the fits and checks (default 0)")
    p.add_argument(
        "--recovery",
        type=int,
        default=None,
        metavar="N",
        help="parameter recovery: N simulated participants with known settings",
    )
    p.add_argument(
        "--trials-per-task", type=int, default=3, help="--recovery: trials per task and phase"
    )
    p.set_defaults(func="calibrate:calibrate")

    p = sub.add_parser(
        "session", help="a real participant's session; the experimenter drives it from here"
    )
    p.add_argument("protocol", help="protocol file with participants.real")
    p.add_argument("--participant", required=True, help="pseudonym, e.g. P07 (never a name)")
    p.add_argument(
        "--input", choices=["keyboard", "joystick"], default=None, help="default: the protocol's"
    )
    p.add_argument("--out", default=None, help="run folder, may be shared (default runs/<study>)")
    p.add_argument("--resume", action="store_true", help="continue this participant's session")
    p.add_argument(
        "--countdown", type=float, default=3.0, help="wait after start before a trial [s]"
    )
    p.set_defaults(func="study:session")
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
        module, name = args.func.split(":")
        func = getattr(importlib.import_module(f"study.commands.{module}"), name)
        code: int = func(args)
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
