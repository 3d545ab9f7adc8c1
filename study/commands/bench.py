"""``sari bench`` and ``sari experiment``: benchmarks and the paper's simulations."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from study.commands.command_spec import Command
from study.commands.flags import workers_option
from study.errors import UsageError


def bench_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari bench``."""
    p.add_argument("what", choices=["safety", "sim", "step", "train", "study", "fit", "floor"])
    p.add_argument(
        "--participants",
        type=int,
        default=4,
        help="study, floor: simulated participants of protocols/paper.yaml (default 4)",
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
        default=None,
        help="study, fit: training profiles to compare, the reference first (default "
        "paper,fast); floor: the one profile sampled (default fast)",
    )
    p.add_argument("--run", default=None, help="fit: the run folder whose recordings are fit")


def bench(args: argparse.Namespace) -> int:
    """Run one benchmark and print its result."""
    if args.n is not None and args.n < 1:
        raise UsageError(f"bench -n must be a positive count, got {args.n}")
    result: dict[str, object]
    if args.fuzz and args.what != "safety":
        raise UsageError(f"--fuzz is for `sari bench safety`, not {args.what!r}")
    if args.what == "safety" and args.fuzz:
        from study.bench.safety_fuzz import fuzz_safety

        result = fuzz_safety(n=args.n or 100_000, seed=args.seed)
    elif args.what == "safety":
        from study.bench.recorded_states import bench_safety_recorded

        result = bench_safety_recorded(n=args.n or 10_000, seed=args.seed)
    elif args.what == "sim":
        from study.bench.sim import bench_sim

        result = bench_sim(steps=args.n or 5000)
    elif args.what == "step":
        from study.bench.step import bench_step

        result = bench_step(trials=args.n or 6, seed=args.seed)
    elif args.what == "study":
        from study.bench.study import bench_study

        if args.participants < 1:
            raise UsageError(f"--participants must be >= 1, got {args.participants}")
        result = bench_study(
            participants=args.participants, seed=args.seed or 1, profiles=_profiles(args, 1)
        )
    elif args.what == "fit":
        result = _bench_fit(args)
    elif args.what == "floor":
        from study.bench.floor import bench_floor

        if args.participants < 1:
            raise UsageError(f"--participants must be >= 1, got {args.participants}")
        (profile,) = _profiles(args, 1, most=1, default="fast")
        result = bench_floor(participants=args.participants, seed=args.seed or 1, profile=profile)
    else:
        from study.bench.train import bench_train

        result = bench_train(interactions=args.n or 30, seed=args.seed)
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:>16}: {value}")
    return 0


def _profiles(
    args: argparse.Namespace, least: int = 2, most: int | None = None, default: str = "paper,fast"
) -> tuple[str, ...]:
    """The ``--profiles`` names, ``least`` to ``most`` of them (``default`` when not given).

    ``bench fit`` compares two, ``study`` runs one or more, ``floor`` samples one.
    """
    from study.run.learners import TRAINING_PROFILES

    given = default if args.profiles is None else str(args.profiles)
    names = tuple(n.strip() for n in given.split(",") if n.strip())
    unknown = [n for n in names if n not in TRAINING_PROFILES]
    too_many = most is not None and len(names) > most
    if len(names) < least or too_many or len(set(names)) < len(names) or unknown:
        count = "one name" if most == 1 else "one or more" if least == 1 else "two or more"
        count += "" if most == 1 else " different names"
        raise UsageError(
            f"--profiles needs {count} of {', '.join(sorted(TRAINING_PROFILES))}, got {given!r}"
        )
    return names


def _bench_fit(args: argparse.Namespace) -> dict[str, object]:
    from study.bench.fit_quality import bench_fit
    from study.run.learners import TRAINING_PROFILES

    if args.run is None or not Path(args.run).is_dir():
        raise UsageError(f"`sari bench fit` needs --run FOLDER of a recorded run, got {args.run}")
    old, new = _profiles(args)[:2]
    return bench_fit(
        args.run,
        dict(TRAINING_PROFILES[old].get("sari", {})),
        dict(TRAINING_PROFILES[new].get("sari", {})),
        seeds=(args.seed, args.seed + 1),
    )


def experiment_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari experiment``."""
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


def experiment(args: argparse.Namespace) -> int:
    """Run one of the paper's simulations; write its table and figure."""
    from analysis.figures import experiment_figure, save
    from study.experiments.suite import run_experiment

    table = run_experiment(args.name, seeds=args.seeds, workers=args.workers, quick=args.quick)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = args.name.replace("-", "_")
    (out / f"{stem}.json").write_text(json.dumps(table, indent=1) + "\n")
    figure = save(experiment_figure(table), out / f"{stem}.png")
    if args.json:
        print(json.dumps({k: v for k, v in table.items() if k not in ("beta", "per_seed")}))
    else:
        for key, value in table.items():
            if key not in ("beta", "per_seed"):
                print(f"{key:>14}: {value}")
        print(f"{'table':>14}: {out / f'{stem}.json'}")
        print(f"{'figure':>14}: {figure}")
    return 0


EXPERIMENT = Command(
    "experiment",
    "the paper's simulations: recognition, return, new-tasks",
    experiment_arguments,
    experiment,
)
"""``sari experiment``."""


BENCH = Command(
    "bench",
    "benchmarks (JSON with --json)",
    bench_arguments,
    bench,
)
"""``sari bench``."""
