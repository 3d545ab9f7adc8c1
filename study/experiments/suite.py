"""Running an experiment over seeds, the mean table, and the claims it checks."""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from study.experiments.common import EXPERIMENTS, map_seeds
from study.experiments.new_tasks import new_tasks_seed
from study.experiments.recognition import recognition_seed
from study.experiments.returning import return_seed


def mean_nested(items: Sequence[Any]) -> Any:
    """Mean over seeds of equally shaped nested dicts of numbers (lists are averaged first)."""
    first = items[0]
    if isinstance(first, dict):
        return {k: mean_nested([it[k] for it in items]) for k in first}
    values = [float(np.mean(it)) if isinstance(it, list) else float(it) for it in items]
    return float(np.mean(values))


def run_experiment(
    name: str, seeds: int = 5, workers: int | None = None, quick: bool = False
) -> dict[str, Any]:
    """Run one experiment over ``seeds`` seeds and return its JSON table.

    Args:
        name: ``recognition``, ``return`` or ``new-tasks``.
        seeds: Number of independent seeds (0 .. seeds-1).
        workers: Worker processes (default: the machine's cores).
        quick: Shorter training (``recognition``, ``return``); for ``new-tasks``,
            two noise levels only.
    """
    from study.errors import UsageError

    if name not in EXPERIMENTS:
        raise UsageError(f"unknown experiment {name!r} (known: {', '.join(EXPERIMENTS)})")
    if seeds < 1:
        raise UsageError(f"--seeds must be >= 1, got {seeds}")
    workers = workers or os.cpu_count() or 1
    fn = {"recognition": recognition_seed, "return": return_seed, "new-tasks": new_tasks_seed}[name]
    per_seed = map_seeds(functools.partial(fn, quick=quick), list(range(seeds)), workers)
    table: dict[str, Any] = {"experiment": name, "seeds": seeds, "quick": quick}
    if name == "recognition":
        table["final_error_m"] = mean_nested([r["errors"] for r in per_seed])
        table["per_seed"] = [r["errors"] for r in per_seed]
    elif name == "return":
        table["mean_beta"] = mean_nested([r["mean_beta"] for r in per_seed])
        table["success"] = mean_nested([r["success"] for r in per_seed])
        table["beta"] = per_seed[0]["beta"]
        table["dt"] = 0.02
    else:
        table["effort"] = mean_nested([r["effort"] for r in per_seed])
        table["success"] = mean_nested([r["success"] for r in per_seed])
        table["sigmas"] = [float(s) for s in per_seed[0]["effort"]["seen"]["sari"]]
    table["claims"] = check_claims(table)
    return table


def check_claims(table: dict[str, Any]) -> dict[str, bool]:
    """The paper's claims that ``table`` should reproduce, each true or false."""
    name = table["experiment"]
    if name == "recognition":
        err = table["final_error_m"]
        return {
            "sari_below_dagger_at_3": err["sari"]["3"] < err["dagger"]["3"],
            "sari_below_dagger_at_5": err["sari"]["5"] < err["dagger"]["5"],
            "sari_improves_with_demos": err["sari"]["5"] <= err["sari"]["3"],
        }
    if name == "return":
        mb = table["mean_beta"]
        return {
            "sari_beta_at_least_0.6": mb["sari"] >= 0.6,
            "sari_beta_twice_dropout": mb["sari"] >= 2 * mb["dropout"],
        }
    eff, win = table["effort"], table["success"]
    sig = [str(s) for s in table["sigmas"]]
    return {
        "seen_effort_at_most_0.7x": all(
            eff["seen"]["sari"][s] <= 0.7 * eff["seen"]["noassist"][s] for s in sig
        ),
        "new_effort_at_most_1.1x": all(
            eff["new"]["sari"][s] <= 1.1 * eff["new"]["noassist"][s] for s in sig
        ),
        "new_success_within_5_points": all(
            win["new"]["sari"][s] >= win["new"]["noassist"][s] - 0.05 for s in sig
        ),
    }
