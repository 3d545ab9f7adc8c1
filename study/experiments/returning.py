"""Return (paper Fig. 7): the glass, seen 5 times, under shared control with test-time deviations.

The learned assistant (discriminator confidence) and Dropout (the same
encoder-decoder's MC-dropout spread, :class:`assist.dropout.DropoutDAgger`)
are fit on the same five demonstrations. Each confidence signal is then
calibrated on held-out *unseen* behaviour of the same participant (deformed
copies of held-out glass demonstrations and a new task, the cup) so that it
trusts the same share :data:`TRUST_SHARE` of those steps: beta starts above
that threshold and rises linearly to ``beta_max`` at the confidence where the
shipped arbitration saturates (the same shape for both, the agreement gate on
for both). Then the participant lifts the glass with test-time deviations
(noise, speed, a different start pose), pushing throughout, and the mean beta
of each is measured. The ROC and AUC of both signals, seen steps (unassisted
deviated glass trials) against the unseen ones, are reported too.

The authors' Ours and Dropout are rows of the same seeds, run as their code ran
them (:mod:`study.experiments.returning_authors`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from assist.arbitration import ArbitrationConfig
from assist.data import Interaction
from assist.deform import DeformConfig, negatives_with_onset
from assist.dropout import DEFAULT_DROPOUT, DropoutDAgger
from assist.sari import SariAssistant, SariConfig
from study.experiments.claims import against, auc, paired, roc
from study.experiments.learner_settings import configs
from study.experiments.returning_authors import authors_return, authors_return_table
from study.experiments.scripted import Detour, detour_trial, record_demos, replayed_confidences
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant

TRUST_SHARE = 0.1
"""Share of unseen steps each signal is calibrated to trust (the matched operating point)."""
DEVIATIONS = 3
"""Test-time trials per seed, each with its own noise, speed and start pose."""
MODELS = ("sari", "dropout")


def confidences(model: SariAssistant, inter: Interaction, onset: int = 0) -> np.ndarray:
    """The model's confidence on every human-input step of ``inter`` from ``onset`` (replayed)."""
    return replayed_confidences(model, inter, onset)


def matched(base: ArbitrationConfig, threshold: float) -> ArbitrationConfig:
    """The shipped arbitration shape, starting at ``threshold``, saturating where it did."""
    full = base.offset + base.beta_max / base.gain
    t = min(max(threshold, 0.0), full - 0.01)
    return dataclasses.replace(base, offset=t, gain=base.beta_max / (full - t))


def glass_data(scene: Any, rng: np.random.Generator) -> dict[str, Any]:
    """Training demos, unseen behaviour (with onsets), test deviations and seen deviated trials."""
    person = SimulatedConfig(sigma=0.1)
    demos = record_demos(scene, "glass", 5, person, rng)
    held = record_demos(scene, "glass", 3, person, rng)
    new = record_demos(scene, "cup", 2, person, rng)
    made = negatives_with_onset(
        [(np.asarray(d.q), np.asarray(d.a_h)) for d in held], 6, rng, DeformConfig(), 0.02
    )
    unseen = [(Interaction(q, a, "glass"), onset) for q, a, onset in made]
    unseen += [(d, 0) for d in new]
    deviations = []
    for _ in range(DEVIATIONS):
        cfg = dataclasses.replace(
            person,
            sigma=float(rng.uniform(0.05, 0.2)),
            speed=float(rng.uniform(0.7, 1.0)),
            probe_after=1e6,  # shared control throughout: no letting go to watch
            probe_max=1e6,
        )
        deviations.append((cfg, int(rng.integers(2**31))))
    seen = [
        record_demos(
            scene,
            "glass",
            1,
            cfg,
            np.random.default_rng(ts),
            participant=Detour(SimulatedParticipant(cfg)),
        )[0]
        for cfg, ts in deviations
    ]
    return {"demos": demos, "unseen": unseen, "deviations": deviations, "seen": seen}


def signals(model: SariAssistant, data: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """The model's confidence on the seen deviated steps and on the unseen steps."""
    c_unseen = np.concatenate([confidences(model, d, o) for d, o in data["unseen"]])
    c_seen = np.concatenate([confidences(model, d) for d in data["seen"]])
    return c_seen, c_unseen


def dropout_auc(
    scene: Any, config: SariConfig, params: dict[str, Any], rng: np.random.Generator
) -> float:
    """The tuning objective of ``sari tune dropout``: AUC of its confidence, seen vs unseen."""
    data = glass_data(scene, rng)
    model = DropoutDAgger(
        dataclasses.replace(config, dropout=params["dropout"]), samples=params["samples"]
    )
    model.fit(data["demos"])
    return auc(*signals(model, data))


def return_seed(seed: int, quick: bool = False) -> dict[str, Any]:
    """One independent seed of the return experiment."""
    from robot.scene import Scene

    rng = np.random.default_rng([seed, 2])
    out: dict[str, Any] = {"seed": seed}
    with Scene() as scene:
        data = glass_data(scene, rng)
        demos, deviations = data["demos"], data["deviations"]
        sari_config, _ = configs(seed, quick)
        models: dict[str, SariAssistant] = {
            "sari": SariAssistant(sari_config),
            "dropout": DropoutDAgger(dataclasses.replace(sari_config, dropout=DEFAULT_DROPOUT)),
        }
        for name, model in models.items():
            model.fit(demos)
            c_seen, c_unseen = signals(model, data)
            threshold = float(np.quantile(c_unseen, 1.0 - TRUST_SHARE))
            arbitration = matched(model.config.arbitration, threshold)
            tuned = model.with_arbitration(arbitration)
            betas, defaults, wins, series = [], [], [], []
            for cfg, ts in deviations:
                for which, assistant in (("matched", tuned), ("default", model)):
                    result = detour_trial(scene, cfg, ts, assistant)
                    if which == "matched":
                        betas.append(result.mean_beta)
                        wins.append(result.success)
                        series.append(result.steps["beta"].tolist())
                    else:
                        defaults.append(result.mean_beta)
            out[name] = {
                "mean_beta": float(np.mean(betas)),
                "mean_beta_default": float(np.mean(defaults)),
                "success": float(np.mean(wins)),
                "auc": auc(c_seen, c_unseen),
                "threshold": threshold,
                "unseen_trusted": float((c_unseen > arbitration.offset).mean()),
                "seen_trusted": float((c_seen > arbitration.offset).mean()),
                "beta": series[0],
                "roc": roc(c_seen, c_unseen),
            }
        out.update(authors_return(scene, data, seed, quick))
    return out


def return_table(per_seed: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Means over seeds, one trial's beta, the ROC of the first seed and the claims of Fig. 7."""
    keys = ("mean_beta", "mean_beta_default", "success", "auc", "unseen_trusted", "seen_trusted")
    values = {m: {k: [float(r[m][k]) for r in per_seed] for k in keys} for m in MODELS}
    table: dict[str, Any] = {
        key: {m: float(np.mean(values[m][key])) for m in MODELS} for key in keys
    }
    table["per_seed"] = {m: values[m] for m in MODELS}
    table["beta"] = {m: per_seed[0][m]["beta"] for m in MODELS}
    table["roc"] = {m: per_seed[0][m]["roc"] for m in MODELS}
    table["dt"] = 0.02
    table["trust_share"] = TRUST_SHARE
    sari, drop = values["sari"], values["dropout"]
    table["claims"] = {
        "sari_beta_above_dropout": paired(sari["mean_beta"], drop["mean_beta"], "greater"),
        "sari_auc_above_dropout": paired(sari["auc"], drop["auc"], "greater"),
        "sari_keeps_most_control": against(sari["mean_beta"], "greater", 0.5),
    }
    theirs = authors_return_table(per_seed)  # seeds recorded before the authors' rows: none
    if theirs:
        table["authors"] = theirs["means"]
        for key in ("per_seed", "beta", "roc"):
            table[key].update(theirs[key])
        table["authors_trust_threshold"] = theirs["trust_threshold"]
        table["claims"].update(theirs["claims"])
    return table
