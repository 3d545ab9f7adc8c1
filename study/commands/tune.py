"""``sari tune``: search one method's hyperparameters on the tuning seeds."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from study.commands.command_spec import Command
from study.commands.flags import workers_option


def tune_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari tune``."""
    p.add_argument("method", choices=["bayes", "dagger", "dropout", "sari"])
    p.add_argument("--trials", type=int, default=8, help="configurations tried (default 8)")
    p.add_argument("--seeds", type=int, default=3, help="tuning seeds used (default 3)")
    workers_option(p)
    p.add_argument("--out", default="runs/tune", help="folder for tune_METHOD.json")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")


def tune(args: argparse.Namespace) -> int:
    """Run the search; write ``DIR/tune_METHOD.json`` (the log and the chosen values)."""
    from study.errors import UsageError
    from study.experiments.seeds import TUNING_SEEDS
    from study.experiments.tune import tune as search

    if not 1 <= args.seeds <= len(TUNING_SEEDS):
        raise UsageError(f"--seeds must be in 1..{len(TUNING_SEEDS)}, got {args.seeds}")
    result = search(
        args.method, trials=args.trials, seeds=TUNING_SEEDS[: args.seeds], workers=args.workers
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"tune_{args.method}.json"
    path.write_text(json.dumps(result, indent=1) + "\n")
    if args.json:
        print(json.dumps(result))
    else:
        for row in result["log"]:
            print(f"trial {row['trial']:>2}: score {row['score']:.4f}  {row['params']}")
        print(f"chosen (trial {result['chosen_trial']}): {result['chosen']}")
        print(f"log: {path}")
    return 0


TUNE = Command(
    "tune",
    "search a method's hyperparameters on the tuning seeds",
    tune_arguments,
    tune,
)
"""``sari tune``."""
