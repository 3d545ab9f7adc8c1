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

from study.errors import UsageError

if TYPE_CHECKING:
    from study.studies import StudiesPlan


def _ns(text: str) -> list[int]:
    try:
        return [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise UsageError(f"--n: expected integers separated by commas, got {text!r}") from None


def _train(args: argparse.Namespace) -> dict[str, str]:
    return {"profile": args.training} if args.training else {}


def _sizing(args: argparse.Namespace) -> dict[str, Any]:
    """``studies`` and ``precision`` of the plan: a fixed count, or a precision and its cap."""
    from study.studies.plan import MAX_STUDIES

    precision = getattr(args, "precision", None)
    cap = getattr(args, "max_studies", None)
    if precision is None:
        if cap is not None:
            raise UsageError("--max-studies caps --precision; give --studies without it")
        return {"studies": 96 if args.studies is None else args.studies, "precision": None}
    if args.studies is not None:
        raise UsageError("--precision sizes the studies itself; cap them with --max-studies")
    return {"studies": MAX_STUDIES if cap is None else cap, "precision": precision}


def _execute(args: argparse.Namespace, plan: StudiesPlan, out: Path) -> int:
    from study.studies import execute, render_text, summarize

    print(f"results folder: {out} (the same command again resumes it)", file=sys.stderr)
    records = execute(
        plan,
        out,
        workers=args.workers,
        backend=args.backend,
        address=args.address,
        drop=args.drop_recordings,
    )
    summary = summarize(plan, records, out)
    if args.json:
        print((out / "table.json").read_text())
    else:
        print(render_text(plan, summary))
    return 0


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
        "power", protocol, ns=_ns(args.n), seed=args.seed, train=_train(args), **_sizing(args)
    )
    out = Path(args.out) if args.out else Path("runs") / f"power-{protocol.study}"
    return _execute(args, plan, out)


def sweep(args: argparse.Namespace) -> int:
    """P(verdict = supported) per hypothesis over a grid of protocol overrides."""
    from study.protocol import load_protocol
    from study.studies import expand_grid, new_plan

    protocol = load_protocol(args.protocol)
    points = expand_grid(args.vary or [])
    sizing = _sizing(args)
    plan = new_plan(
        "sweep", protocol, ns=[args.n], seed=args.seed, points=points, train=_train(args), **sizing
    )
    count = sizing["studies"] if plan.precision is None else f"up to {plan.studies}"
    print(
        f"{len(points)} grid points x {count} studies x {args.n} participants",
        file=sys.stderr,
    )
    out = Path(args.out) if args.out else Path("runs") / f"sweep-{protocol.study}"
    return _execute(args, plan, out)
