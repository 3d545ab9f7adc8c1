"""``sari bench fit``: held-out quality of the learned assistant's training settings.

A training setting is only a speed-up if the fit it makes is as good: this
bench fits the learned assistant with two settings (``SariConfig`` overrides)
on the same recorded interactions of a run folder and measures both on the same
held-out interactions:

- ``action_error``: the decoder's squared error in predicting the human's joint
  velocities at run time (latent mean from the history), relative to the
  commands' own energy (0: perfect, 1: as bad as predicting zero);
- ``auc``: the discriminator's area under the ROC curve, held-out recordings
  against deformations of them (the same raw deformations for both settings).

Each data set is one participant's history in recorded order; every sixth
interaction is held out. A setting with ``warm_start`` is measured as the study
uses it: a cold fit on the first ``start`` interactions, then warm refits every
``every`` interactions up to the last; the other is fit cold on the same last
set.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from assist.data import Interaction
from assist.sari import SariAssistant
from study.protocol.assistants import learner_config


def recorded_histories(folder: str | Path) -> list[list[Interaction]]:
    """Every participant's interactions of a run folder, in recorded order."""
    from study.run.stored_trials import interaction_from_record, recorded_of
    from study.store import RunStore

    store = RunStore.open(Path(folder))
    out = []
    for participant in sorted(store.trials()["participant"].unique()):
        rec = recorded_of(store, str(participant))
        out.append(
            [
                interaction_from_record(row, rec.steps.get(tid, _empty()))
                for tid, row in rec.rows.items()
                if row.get("outcome") != "skipped"
            ]
        )
    return out


def _empty() -> Any:
    import pandas as pd

    return pd.DataFrame()


def held_out_quality(model: SariAssistant, hold: Sequence[Interaction], seed: int) -> dict:
    """Action error and AUC of a fitted model on held-out interactions."""
    import torch

    from assist.sari.samples import discriminator_samples
    from assist.sari.training import discriminator_auc, discriminator_inputs
    from assist.steps import stack

    norm = model.norm
    if norm is None:
        raise ValueError("held_out_quality: the model is not fitted")
    pairs = [(np.asarray(i.q), np.asarray(i.a_h)) for i in hold]
    data = stack(norm, pairs)
    rows = data.active
    with torch.no_grad():
        feats = torch.as_tensor(data.features[rows], dtype=torch.float32)
        q = torch.as_tensor(data.q[rows], dtype=torch.float32)
        mean, _ = model.encoder(feats)
        predicted = model.decoder(torch.cat([q, mean], dim=1)).numpy()
    scale = norm.a_scale
    err = float(np.sum(((predicted - data.a[rows]) * scale) ** 2))
    energy = float(np.sum((data.a[rows] * scale) ** 2))
    rng = np.random.default_rng(seed)
    pos, neg = discriminator_samples(pairs, norm, model.config, rng, hold[0].dt, augment=False)
    xp = discriminator_inputs(model.encoder, model.decoder, pos)
    xn = discriminator_inputs(model.encoder, model.decoder, neg)
    return {
        "action_error": err / energy,
        "auc": discriminator_auc(model.discriminator, xp, xn),
    }


def fit_setting(
    train: Sequence[Interaction], overrides: Mapping[str, Any], seed: int, start: int, every: int
) -> tuple[SariAssistant, float, int]:
    """Fit one setting as the study would; the model, its CPU seconds and its number of fits."""
    config = learner_config("sari", overrides, {"seed": seed})
    t0 = time.process_time()
    model = SariAssistant(config)
    if not config.warm_start:
        model.fit(list(train))
        return model, time.process_time() - t0, 1
    sizes = list(range(min(start, len(train)), len(train), every)) + [len(train)]
    fits = 0
    for k, n in enumerate(sizes):
        nxt = SariAssistant(learner_config("sari", overrides, {"seed": seed + k}))
        if k:
            nxt.continue_from(model)
        nxt.fit(list(train[:n]), warm_start=bool(k))
        model, fits = nxt, fits + 1
    return model, time.process_time() - t0, fits


def bench_fit(
    folder: str | Path,
    old: Mapping[str, Any],
    new: Mapping[str, Any],
    seeds: Sequence[int] = (0, 1),
    start: int = 18,
    every: int = 6,
) -> dict[str, object]:
    """Both settings on every participant of ``folder`` and every seed, with the differences."""
    import torch
    from threadpoolctl import threadpool_limits

    from study.bench.machine import machine

    torch.set_num_threads(1)
    with threadpool_limits(limits=1):
        rows = _rows(folder, old, new, seeds, start, every)
    diff_err = [float(r["new_action_error"]) - float(r["old_action_error"]) for r in rows]  # type: ignore[arg-type]
    diff_auc = [float(r["new_auc"]) - float(r["old_auc"]) for r in rows]  # type: ignore[arg-type]
    return {
        "old": dict(old),
        "new": dict(new),
        "rows": rows,
        "mean_action_error_diff": round(float(np.mean(diff_err)), 4),
        "mean_auc_diff": round(float(np.mean(diff_auc)), 4),
        "machine": machine(),
    }


def _rows(
    folder: str | Path,
    old: Mapping[str, Any],
    new: Mapping[str, Any],
    seeds: Sequence[int],
    start: int,
    every: int,
) -> list[dict[str, object]]:
    rows: list[dict[str, object]] = []
    for p, history in enumerate(recorded_histories(folder)):
        hold = history[5::6]
        train = [x for i, x in enumerate(history) if i % 6 != 5]
        for seed in seeds:
            row: dict[str, object] = {"dataset": p, "seed": seed, "train": len(train)}
            for name, setting in (("old", old), ("new", new)):
                model, cpu, fits = fit_setting(train, setting, seed, start, every)
                quality = held_out_quality(model, hold, 1000 + seed)
                row.update({f"{name}_{k}": round(v, 4) for k, v in quality.items()})
                row[f"{name}_cpu_s"] = round(cpu, 2)
                row[f"{name}_fits"] = fits
            rows.append(row)
    return rows
