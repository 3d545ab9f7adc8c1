"""Synthetic trial and survey tables of the paper's design, with a known truth per cell."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pandas as pd

# phase -> (tasks, conditions, trials per task), as in protocols/paper.yaml
PAPER = {
    "known_demos": (["notepad", "tape"], ["noassist"], 3),
    "known": (["notepad", "tape"], ["bayes", "sari"], 3),
    "learn": (["cup", "drawer"], ["sari", "noassist"], 9),
    "revisit": (["notepad", "tape"], ["noassist", "sari_task", "sari_all"], 3),
}

Truth = Callable[[str, str, int], float]


def good_truth(phase: str, condition: str, repetition: int) -> float:
    """sari ~ bayes < noassist, learning over the rounds, sari_all ~ sari_task."""
    if condition == "noassist":
        return 1.0
    if phase == "learn":
        return 0.95 - 0.05 * repetition
    return 0.6


def make_trials(
    truth: Truth = good_truth,
    *,
    seed: int = 0,
    n: int = 10,
    phases: dict[str, tuple[list[str], list[str], int]] | None = None,
    noise: float = 0.05,
) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n):
        offset = rng.normal(0.0, 0.05)
        for phase, (tasks, conditions, k) in (phases or PAPER).items():
            trial = 0
            for condition in conditions:
                for task in tasks:
                    for repetition in range(k):
                        effort = truth(phase, condition, repetition) + offset
                        rows.append(
                            {
                                "participant": f"S{i + 1:02d}",
                                "phase": phase,
                                "task": task,
                                "condition": condition,
                                "repetition": repetition,
                                "trial": trial,
                                "model_round": repetition // 3 if condition != "noassist" else -1,
                                "success": float(rng.random() < 0.9),
                                "duration_s": 10.0,
                                "input_time_s": 5.0,
                                "effort": effort + rng.normal(0.0, noise),
                                "mean_beta": 0.5,
                                "final_error_m": 0.01,
                            }
                        )
                        trial += 1
    return pd.DataFrame(rows)


def make_survey(center: float = 5.5, *, seed: int = 0, synthetic: bool = True) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(10):
        trait = rng.normal(0.0, 0.8)
        for scale in ("recognize", "replicate", "prefer"):
            for item in range(3):
                value = np.clip(np.round(center + trait + rng.normal(0.0, 0.6)), 1, 7)
                rows.append(
                    {
                        "participant": f"S{i + 1:02d}",
                        "scale": scale,
                        "item": item,
                        "value": float(value),
                        "synthetic": synthetic,
                    }
                )
    return pd.DataFrame(rows)
