"""``sari validate``, ``run``, ``resume``, ``session``, ``demo``, ``report`` and ``power``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from study.commands.command_spec import Command
from study.commands.flags import workers_option
from study.errors import UsageError


def validate_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari validate``."""
    p.add_argument("file", nargs="?", default=None, help="protocol file, e.g. protocols/paper.yaml")
    p.add_argument(
        "--bounds",
        action="store_true",
        help="print the table of plausible values with their units (Markdown) instead",
    )


def validate(args: argparse.Namespace) -> int:
    """Check a protocol with every check ``sari run`` makes, and print its summary and warnings.

    The checks: the schema, every number against the bounds table, the derived
    quantities, the scene's layout on the table and, with the arm loaded headless,
    every target's reach (:func:`study.protocol.scene.check_reachable`).
    """
    from study.protocol import describe, load_protocol, protocol_sha256
    from study.protocol.plausible import unusual
    from study.protocol.scene import check_reachable

    if args.bounds:
        from study.protocol.bounds import markdown_table

        print(markdown_table())
        return 0
    if args.file is None:
        raise UsageError("sari validate: give a protocol file (or --bounds for the table)")
    protocol = load_protocol(args.file)
    check_reachable(protocol.scene, protocol.source)
    print(describe(protocol))
    print(f"sha256: {protocol_sha256(protocol)}")
    warnings = unusual(protocol)
    for line in warnings:
        print(f"warning: {line}")
    print(f"{args.file}: valid" + (f" ({len(warnings)} warning(s))" if warnings else ""))
    return 0


def _phases(text: str | None) -> list[str] | None:
    return None if text is None else [name.strip() for name in text.split(",") if name.strip()]


def _free(out: Path, force: bool) -> None:
    """Make sure ``out`` holds no run: refuse one (naming resume and --force), or delete it."""
    import shutil

    from study.store import JOURNAL, META

    held = [out / name for name in (META, JOURNAL) if (out / name).is_file()]
    if not held:
        return
    if not force:
        raise UsageError(
            f"{out} already holds a run ({held[0].name}): `sari resume {out}` continues it, "
            f"`sari run ... --out {out} --force` replaces it, or choose another --out"
        )
    shutil.rmtree(out)
    print(f"deleted the run in {out} (--force)", file=sys.stderr)


def _count(folder: Path) -> int:
    """Trials journaled in a run folder (0 when it holds none yet)."""
    from study.store import RunReader

    return len(RunReader.open(folder).done()) if (folder / "meta.json").is_file() else 0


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


def run_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari run``."""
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


def run(args: argparse.Namespace) -> int:
    """Run a protocol with simulated participants (everything checked before the folder is made)."""
    from study.protocol import load_protocol, with_overrides
    from study.protocol.plausible import unusual
    from study.run.runner import run

    protocol = load_protocol(args.protocol)
    if args.participants is not None:  # refused here, before any folder exists
        with_overrides(protocol, **{"participants.simulated.count": args.participants})
    for line in unusual(protocol):
        print(f"sari: warning: {line}", file=sys.stderr)
    out = Path(args.out) if args.out is not None else Path("runs") / protocol.study
    _free(out, args.force)
    folder = run(
        protocol,
        out,
        args.participants,
        args.workers,
        args.seed,
        backend=args.backend,
        address=args.address,
        phases=_phases(args.phases),
        train={"profile": args.training} if getattr(args, "training", None) else None,
    )
    picked = set(_phases(args.phases) or [p.name for p in protocol.phases])
    per = sum(p.trials for p in protocol.phases if p.name in picked)
    planned = per * (args.participants or protocol.participants.count)
    print(f"trials recorded: {_count(folder)} of {planned} planned")
    print(f"run folder: {folder}")
    return 0


def resume_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari resume``."""
    p.add_argument("folder", help="the run folder")
    workers_option(p)
    _batch_options(p)


def resume(args: argparse.Namespace) -> int:
    """Continue a stopped run; prints the trials found recorded and the trials run now."""
    from study.run.runner import resume

    before = _count(Path(args.folder))
    folder = resume(
        args.folder,
        workers=args.workers,
        backend=args.backend,
        address=args.address,
        phases=_phases(args.phases),
    )
    after = _count(folder)
    print(f"trials recorded: {after} ({before} found recorded, {after - before} run now)")
    print(f"run folder: {folder}")
    return 0


def session_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari session``."""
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


def session(args: argparse.Namespace) -> int:
    """A real participant's session."""
    from study.session import run_session

    result = run_session(
        args.protocol,
        args.participant,
        input_kind=args.input,
        out=args.out,
        resume=args.resume,
        countdown=args.countdown,
    )
    return 0 if result.complete else 1


def demo_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari demo``."""
    p.add_argument("--out", default="runs/demo", help="run folder (default: runs/demo)")
    workers_option(p)
    p.add_argument("--seed", type=int, default=None, help="run seed (default: the protocol's)")


def demo(args: argparse.Namespace) -> int:
    """The demo study (protocols/demo.yaml) end to end, then its report and verdicts."""
    import time

    from study.run.runner import resume, run

    out = Path(args.out)
    protocol = Path(__file__).resolve().parents[2] / "protocols" / "demo.yaml"
    t0 = time.perf_counter()
    if (out / "meta.json").is_file():
        print(f"{out} holds a run: resuming it (remove the folder for a fresh one)")
        folder = resume(out, workers=args.workers)
    else:
        print(f"running {protocol.name} with simulated participants into {out}")
        folder = run(protocol, out, workers=args.workers, seed=args.seed)
    print(f"run folder: {folder} ({time.perf_counter() - t0:.0f} s)")
    path = _write_report(folder)
    _print_verdicts(path)
    print(f"report: {path} ({time.perf_counter() - t0:.0f} s in all)")
    return 0


def _print_verdicts(path: Path) -> None:
    """Each hypothesis' verdict (and its reason) from the report's stats.json."""
    import json as json_module

    stats = json_module.loads((path.parent / "stats.json").read_text())
    plan = stats["plan"]
    print(f"plan sha256 {plan['sha256']}: {plan['note']}")
    for record in stats["hypotheses"]:
        reason = f" ({record['reason']})" if record.get("reason") else ""
        print(f"{record['hypothesis']:>7}: {record['verdict']}{reason}")


def _write_report(folder: Path, plan: str | None = None, twins: str | None = None) -> Path:
    from analysis.report import write_report

    return write_report(folder, plan=plan, twins=twins)


def report_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari report``."""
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


def report(args: argparse.Namespace) -> int:
    """Statistics, verdicts and figures of a run."""
    from study.store.integrity import checked

    checked(args.folder, "report")  # damage stops here; deviations go to the report's top
    path = _write_report(
        Path(args.folder), getattr(args, "plan", None), getattr(args, "twins", None)
    )
    _print_verdicts(path)
    print(f"report: {path}")
    print(f"statistics: {path.parent / 'stats.json'}")
    return 0


def power(args: argparse.Namespace) -> int:
    """Participants each hypothesis' decision rule (and each test) needs for 80 % power."""
    import json as json_module

    from analysis.report import power_document
    from study.store.integrity import checked

    checked(args.folder, "power")
    document = power_document(args.folder, getattr(args, "plan", None))
    if args.json:
        print(json_module.dumps(document, indent=2))
        return 0
    print(f"plan sha256 {document['plan']['sha256']}: {document['plan']['note']}")
    for row in document["rules"]:
        floor = f" ({row['floor_reason']})" if row["floor"] else ""
        low, high = row.get("observed_power_low"), row.get("observed_power_high")
        interval = f" (95 % interval {low:.2f}-{high:.2f})" if low is not None else ""
        print(
            f"{row['hypothesis']:>7}: n required {row['n_required'] or 'not reached'}{floor}; "
            f"observed power at n = {row['n_observed']}: {row['power_at_observed']}"
            f"{interval}; {row['basis']}"
        )
    return 0


DEMO = Command(
    "demo",
    "a short simulated study end to end (protocols/demo.yaml), then its report",
    demo_arguments,
    demo,
)
"""``sari demo``."""


VALIDATE = Command(
    "validate",
    "check a study protocol (YAML) with every check `sari run` makes, and summarize it",
    validate_arguments,
    validate,
)
"""``sari validate``."""


RUN = Command(
    "run",
    "run a protocol's simulated participants into a run folder",
    run_arguments,
    run,
)
"""``sari run``."""


REPORT = Command(
    "report",
    "statistics and figures of a run: RUN/report/index.html",
    report_arguments,
    report,
)
"""``sari report``."""


RESUME = Command(
    "resume",
    "continue a stopped run",
    resume_arguments,
    resume,
)
"""``sari resume``."""


SESSION = Command(
    "session",
    "a real participant's session; the experimenter drives it from here",
    session_arguments,
    session,
)
"""``sari session``."""
