"""``sari calibrate``: simulated participants fitted to recorded ones, and parameter recovery.

- ``sari calibrate RUN --participant P07 --out P07.json``: one participant.
- ``sari calibrate RUN --out DIR``: every participant of the run into
  ``DIR/<P>.json``, and ``DIR/twins.yaml``: the run's protocol with its
  participants replaced by their simulated twins (``sari run DIR/twins.yaml``
  runs them; ``sari report RUN --twins TWIN_RUN`` puts them next to the people).
- ``sari calibrate --recovery N --out DIR``: the parameter recovery of
  :mod:`study.calibrate.recovery`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from study.commands.command_spec import Command
from study.errors import UsageError


def _print_estimates(doc: dict[str, Any]) -> None:
    print(f"{doc['participant']}: styles {doc['styles']}")
    for name, est in doc["parameters"].items():
        flag = "" if est["identifiable"] else f"  not identifiable ({est['note']})"
        print(
            f"  {name:>13} {est['value']:8.4g}  [{est['low']:.4g}, {est['high']:.4g}]"
            f"  {est['method']}{flag}"
        )


def twins_protocol(run_protocol: dict[str, Any], files: list[str]) -> dict[str, Any]:
    """The run's protocol with its participants replaced by the calibrated twins in ``files``."""
    out = {k: v for k, v in run_protocol.items() if k not in ("participants", "survey")}
    out["study"] = f"{run_protocol.get('study', 'study')}_twins"
    out["participants"] = {
        "simulated": {"count": len(files), "calibrated": {"files": files, "draw": "twins"}}
    }
    survey = run_protocol.get("survey")
    if isinstance(survey, dict) and survey.get("synthetic"):
        out["survey"] = survey
    return out


def calibrate_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari calibrate``."""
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


def calibrate(args: argparse.Namespace) -> int:
    """Calibrate one or every participant of a run, or run the parameter recovery."""
    import yaml

    from analysis.load import load
    from study.calibrate.fit import calibrate as fit
    from study.people.files import write_calibration

    if args.recovery is not None:
        if args.run is not None:
            raise UsageError("--recovery simulates its own participants: give no RUN")
        if args.recovery < 1:
            raise UsageError(f"--recovery must be >= 1, got {args.recovery}")
        from study.calibrate.recovery import recovery

        recovery(args.recovery, args.out, seed=args.seed, trials_per_task=args.trials_per_task)
        print((Path(args.out) / "recovery.md").read_text(encoding="utf-8"), end="")
        print(f"recovery: {Path(args.out)} (recovery.csv, recovery.json, recovery.png)")
        return 0
    if args.run is None:
        raise UsageError("give a RUN folder to calibrate, or --recovery N")
    from study.store.integrity import checked

    checked(args.run, "calibrate")
    run = load(args.run)
    if args.participant is not None:
        doc = fit(run, args.participant, seed=args.seed)
        path = write_calibration(doc, args.out)
        _print_estimates(doc)
        print(f"calibration: {path}")
        return 0
    folder = Path(args.out)
    files = []
    for participant in run.participants:
        doc = fit(run, participant, seed=args.seed)
        write_calibration(doc, folder / f"{participant}.json")
        files.append(f"{participant}.json")
        _print_estimates(doc)
    proto = folder / "twins.yaml"
    proto.write_text(
        yaml.safe_dump(twins_protocol(run.protocol, files), sort_keys=False), encoding="utf-8"
    )
    print(f"calibrations: {folder}; the twins' protocol: {proto}")
    return 0


CALIBRATE = Command(
    "calibrate",
    "fit simulated participants to a run's recorded ones (or --recovery N)",
    calibrate_arguments,
    calibrate,
)
"""``sari calibrate``."""
