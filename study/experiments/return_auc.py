"""E2's seen/unseen AUC of each learned-assistant variant's confidence, next to Dropout's.

The return experiment (:mod:`study.experiments.returning`, ``sari experiment
return``) fits the learned assistant and Dropout on five glass demonstrations
and scores their confidence on seen steps (deviated glass trials) against
unseen ones (deformed glass trials and the cup). This module reuses its data
and scoring (:func:`~study.experiments.returning.glass_data`,
:func:`~study.experiments.returning.signals`) for every variant of the
ablation protocol (its ``assistants:`` section: ``SariConfig`` overrides), on
the same evaluation seeds and random streams, so the default's row is the
experiment's own ``auc.sari`` and Dropout's is ``auc.dropout``. Variants that
differ only in arbitration (the gate, the start delay) share the default's
confidence and its AUC; they are fit once.

``python -m study.experiments.return_auc --seeds 10 --workers 1 --out FILE``
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

ABLATION = Path(__file__).resolve().parents[2] / "protocols" / "ablation.yaml"


def variant_overrides(path: Path = ABLATION) -> dict[str, dict[str, Any]]:
    """The protocol's learned-assistant variants (kind ``sari``, sari's recipe, scope unset)."""
    from study.protocol import load_protocol

    protocol = load_protocol(path)
    out: dict[str, dict[str, Any]] = {"sari": {}}
    for name, variant in (protocol.assistants or {}).items():
        if variant.kind == "sari" and variant.recipe == "sari" and variant.scope is None:
            out[name] = dict(variant.config)
    return out


def confidence_key(overrides: dict[str, Any]) -> str:
    """The overrides that change the confidence (arbitration left out), as a sorted key."""
    rest = {k: v for k, v in overrides.items() if k != "arbitration"}
    return json.dumps(rest, sort_keys=True)


def auc_seed(seed: int, variants: dict[str, dict[str, Any]], quick: bool = False) -> dict[str, Any]:
    """One evaluation seed: the AUC of every variant's confidence and of Dropout's."""
    from assist.dropout import DEFAULT_DROPOUT, DropoutDAgger
    from assist.sari import SariAssistant
    from robot.scene import Scene
    from study.experiments.claims import auc
    from study.experiments.learner_settings import configs
    from study.experiments.returning import glass_data, signals
    from study.protocol.assistants import learner_config

    rng = np.random.default_rng([seed, 2])  # the return experiment's stream
    with Scene() as scene:
        data = glass_data(scene, rng)
    base, _ = configs(seed, quick)
    plain = {k: getattr(base, k) for k in ("seed", "steps", "disc_steps", "warm_steps")}
    out: dict[str, Any] = {"seed": seed, "auc": {}}
    done: dict[str, float] = {}
    for name, overrides in variants.items():
        key = confidence_key(overrides)
        if key not in done:
            model = SariAssistant(learner_config("sari", plain, overrides))
            model.fit(data["demos"])
            done[key] = auc(*signals(model, data))
        out["auc"][name] = done[key]
    dropout = DropoutDAgger(dataclasses.replace(base, dropout=DEFAULT_DROPOUT))
    dropout.fit(data["demos"])
    out["auc"]["dropout"] = auc(*signals(dropout, data))
    return out


def auc_table(seeds: int, workers: int = 1, quick: bool = False, skip: int = 0) -> dict[str, Any]:
    """Per-variant AUC on ``seeds`` evaluation seeds after the first ``skip``: mean, 95 % t CI."""
    from scipy import stats

    from study.experiments.seeds import evaluation_seeds, map_seeds

    variants = variant_overrides()
    chosen = list(evaluation_seeds(skip + seeds))[skip:]
    t0 = time.perf_counter()
    per_seed = map_seeds(partial(auc_seed, variants=variants, quick=quick), chosen, workers)
    table: dict[str, Any] = {"evaluation_seeds": chosen, "quick": quick, "variants": variants}
    rows: dict[str, Any] = {}
    for name in [*variants, "dropout"]:
        values = np.array([r["auc"][name] for r in per_seed], dtype=float)
        half = (
            float(stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1) / np.sqrt(len(values)))
            if len(values) > 1
            else float("nan")
        )
        rows[name] = {
            "mean": float(values.mean()),
            "lo": float(values.mean() - half),
            "hi": float(values.mean() + half),
            "per_seed": values.tolist(),
        }
    table["auc"] = rows
    table["wall_s"] = round(time.perf_counter() - t0, 1)
    table["load_average"] = [round(x, 2) for x in os.getloadavg()]
    return table


def main() -> None:
    """Command line: the AUC table as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--skip", type=int, default=0, help="start after this many seeds")
    parser.add_argument("--out", help="also write the JSON here")
    args = parser.parse_args()
    table = auc_table(args.seeds, args.workers, args.quick, args.skip)
    text = json.dumps(table, indent=1)
    if args.out:
        Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
