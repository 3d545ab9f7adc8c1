"""``sari power --simulate PROTOCOL`` and ``sari sweep PROTOCOL``: studies of studies.

``sari power RUN`` (a recorded run's power by resampling) is
:func:`study.commands.study.power`; :func:`power` hands it every call
without ``--simulate``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from study.commands.command_spec import Command
from study.commands.flags import workers_option
from study.errors import UsageError

if TYPE_CHECKING:
    from study.studies import StudiesPlan


def _ns(text: str) -> list[int]:
    try:
        return [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise UsageError(f"--n: expected integers separated by commas, got {text!r}") from None


DEFAULT_STUDIES = 96
"""Studies per cell without ``--precision``: a Wilson 95 % interval of P(supported) at most
about +-0.1 on each side at P = 0.5."""


def _train(args: argparse.Namespace) -> dict[str, str]:
    return {"profile": args.training} if args.training else {}


def sizing(args: argparse.Namespace) -> dict[str, Any]:
    """``studies`` and ``precision`` of the plan: a fixed count, or a precision and its cap."""
    from study.studies.plan import MAX_STUDIES

    precision = getattr(args, "precision", None)
    cap = getattr(args, "max_studies", None)
    if precision is None:
        if cap is not None:
            raise UsageError("--max-studies caps --precision; give --studies without it")
        return {
            "studies": DEFAULT_STUDIES if args.studies is None else args.studies,
            "precision": None,
        }
    if args.studies is not None:
        raise UsageError("--precision sizes the studies itself; cap them with --max-studies")
    return {"studies": MAX_STUDIES if cap is None else cap, "precision": precision}


def _execute(args: argparse.Namespace, plan: StudiesPlan, out: Path) -> int:
    from analysis.power import SimulatedPowerError
    from study.studies import execute, read_folder, render_text, summarize

    if args.report_only:
        records = read_folder(out, plan).records
    else:
        print(f"results folder: {out} (the same command again resumes it)", file=sys.stderr)
        records = execute(
            plan,
            out,
            workers=args.workers,
            backend=args.backend,
            address=args.address,
            drop=args.drop_recordings,
        )
    try:
        summary = summarize(
            plan,
            records,
            out,
            reference=getattr(args, "reference", 0),
            prefixes=args.report_only,
        )
    except SimulatedPowerError as exc:
        if not args.report_only:
            raise
        raise UsageError(
            f"{out}: nothing to report yet ({len(records)} studies journaled; {exc})"
        ) from None
    if args.json:
        print((out / "table.json").read_text())
    else:
        print(render_text(plan, summary))
    return 0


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
    p.add_argument(
        "--report-only",
        action="store_true",
        help="run no study: write and print the tables of what the results folder holds "
        "now (with --precision, an open point counts its studies 0..K-1 that are all there)",
    )


def power_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari power``."""
    p.add_argument("folder", nargs="?", default=None, help="the run folder (without --simulate)")
    p.add_argument("--json", action="store_true", help="print JSON records")
    p.add_argument("--plan", default=None, help="another analysis plan's YAML file (a deviation)")
    _studies_options(p, simulate=True)


def power(args: argparse.Namespace) -> int:
    """P(verdict = supported) per hypothesis and n from simulated studies (or a run's power)."""
    if args.simulate is None:
        if args.folder is None:
            raise UsageError("sari power: give a run folder, or --simulate PROTOCOL")
        from study.commands.study import power as recorded_power

        return recorded_power(args)
    if args.folder is not None:
        raise UsageError(
            f"sari power: give a run folder or --simulate PROTOCOL, not both ({args.folder!r})"
        )
    from study.protocol import load_protocol
    from study.studies import new_plan

    protocol = load_protocol(args.simulate)
    plan = new_plan(
        "power", protocol, ns=_ns(args.n), seed=args.seed, train=_train(args), **sizing(args)
    )
    out = Path(args.out) if args.out else Path("runs") / f"power-{protocol.study}"
    return _execute(args, plan, out)


def sweep_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari sweep``."""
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
    p.add_argument(
        "--reference",
        type=int,
        default=0,
        help="the point the others are compared with, study by study (default 0)",
    )
    _studies_options(p, simulate=False)


def sweep(args: argparse.Namespace) -> int:
    """P(verdict = supported) per hypothesis over a grid of protocol overrides."""
    from study.protocol import load_protocol
    from study.studies import expand_grid, new_plan

    protocol = load_protocol(args.protocol)
    points = expand_grid(args.vary or [])
    size = sizing(args)
    plan = new_plan(
        "sweep", protocol, ns=[args.n], seed=args.seed, points=points, train=_train(args), **size
    )
    if not 0 <= args.reference < len(points):
        raise UsageError(f"--reference {args.reference}: the sweep has points 0..{len(points) - 1}")
    count = size["studies"] if plan.precision is None else f"up to {plan.studies}"
    if not args.report_only:
        print(
            f"{len(points)} grid points x {count} studies x {args.n} participants",
            file=sys.stderr,
        )
    out = Path(args.out) if args.out else Path("runs") / f"sweep-{protocol.study}"
    return _execute(args, plan, out)


POWER = Command(
    "power",
    "participants each hypothesis' decision rule needs for 80%% power, from a run "
    "(RUN) or from simulated studies (--simulate PROTOCOL)",
    power_arguments,
    power,
)
"""``sari power``."""


SWEEP = Command(
    "sweep",
    "P(verdict = supported) over a grid of protocol overrides (simulated)",
    sweep_arguments,
    sweep,
)
"""``sari sweep``."""
