"""Return (paper Fig. 7): the lifted glass, seen 5 times, under shared control throughout."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from assist.base import Assistant
from assist.dropout import DropoutDAgger
from assist.sari import SariAssistant
from study.experiments.common import (
    DROPOUT_QUANTILES,
    configs,
    record_demos,
)
from study.trial.participants import SimulatedConfig, SimulatedParticipant
from study.trial.tasks import get_task


def return_seed(seed: int, quick: bool = False) -> dict[str, Any]:
    """One independent seed of the return experiment."""
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.trial.loop import run_trial

    rng = np.random.default_rng([seed, 2])
    demo_config = SimulatedConfig(sigma=0.1)
    # shared control throughout: this participant never lets go to watch
    pushing = dataclasses.replace(demo_config, probe_after=1e6, probe_max=1e6)
    out: dict[str, Any] = {"seed": seed, "beta": {}, "mean_beta": {}, "success": {}}
    with Scene() as scene:
        demos = record_demos(scene, "glass", 5, demo_config, rng)
        sari_config, dagger_config = configs(seed, quick)
        models: dict[str, Assistant] = {
            "sari": SariAssistant(sari_config),
            "dropout": DropoutDAgger(dagger_config),
        }
        test_rng = np.random.default_rng([seed, 3])
        test_seeds = test_rng.integers(2**31, size=2)
        runs: list[tuple[str, Assistant, float | None]] = [
            ("sari", models["sari"], None),
            *[("dropout", models["dropout"], q) for q in DROPOUT_QUANTILES],
        ]
        models["sari"].fit(demos)
        models["dropout"].fit(demos)
        for name, model, quantile in runs:
            if quantile is not None and isinstance(model, DropoutDAgger):
                model.set_quantile(quantile)
            key = (
                name
                if quantile in (None, DropoutDAgger().config.quantile)
                else f"{name}_q{quantile:g}"
            )
            series, means, wins = [], [], []
            for ts in test_seeds:
                result = run_trial(
                    scene,
                    get_task("glass"),
                    SimulatedParticipant(pushing),
                    model,
                    SafetyFilter(),
                    rng=np.random.default_rng(int(ts)),
                )
                series.append(result.steps["beta"].tolist())
                means.append(result.mean_beta)
                wins.append(result.success)
            if key in ("sari", "dropout"):
                out["beta"][key] = series[0]
            out["mean_beta"][key] = float(np.mean(means))
            out["success"][key] = float(np.mean(wins))
    return out
