"""The authors' rows of the return experiment (paper Fig. 7): their Ours and their Dropout.

Both are fit on the same five glass demonstrations as sari's rows and tested on
the same deviated trials and the same unseen behaviour
(:func:`study.experiments.returning.glass_data`). Untuned and uncalibrated:
their blend is ``beta = C`` after the 2 s human-only start, so each runs as
their code ran it, with no matched operating point. Measured per model:

- ``mean_beta``: mean beta from the end of the human-only start on (their
  logs and plots begin at 2 s), over the deviated trials, shared control
  throughout; ``mean_beta_trial`` over the whole trial;
- ``auc``: chance that a seen step's confidence is above an unseen one's
  (steps with input, the unseen ones from their deviation's onset);
- ``seen_trusted`` / ``unseen_trusted``: share of those steps with C > 0.5.

Their Ours' confidence is its discriminator's P(seen); their Dropout's comes
from the spread of its sampled actions (:class:`assist.authors.AuthorsDropout`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from assist.authors import AuthorsAssistant, AuthorsDropout
from study.experiments.claims import against, auc, paired, roc
from study.experiments.learner_settings import authors_config
from study.experiments.scripted import detour_trial, replayed_confidences

AUTHORS_MODELS = ("authors", "authors_dropout")
"""The authors' rows of the table."""
KEYS = ("mean_beta", "mean_beta_trial", "success", "auc", "unseen_trusted", "seen_trusted")
"""What each of their rows measures per seed."""


def authors_return(
    scene: Any, data: dict[str, Any], seed: int, quick: bool = False
) -> dict[str, Any]:
    """The authors' rows of one seed: fit, confidences, and the deviated trials."""
    theirs = authors_config(seed, quick)
    models: dict[str, AuthorsAssistant] = {
        "authors": AuthorsAssistant(theirs),
        "authors_dropout": AuthorsDropout(theirs),
    }
    out: dict[str, Any] = {}
    for name, model in models.items():
        model.fit(data["demos"])
        c_unseen = np.concatenate([replayed_confidences(model, d, o) for d, o in data["unseen"]])
        c_seen = np.concatenate([replayed_confidences(model, d) for d in data["seen"]])
        after, whole, wins, series = [], [], [], []
        for cfg, ts in data["deviations"]:
            result = detour_trial(scene, cfg, ts, model)
            beta = np.asarray(result.steps["beta"])
            start = model.delay_steps()
            after.append(float(beta[start:].mean()) if len(beta) > start else 0.0)
            whole.append(result.mean_beta)
            wins.append(result.success)
            series.append(beta.tolist())
        out[name] = {
            "mean_beta": float(np.mean(after)),
            "mean_beta_trial": float(np.mean(whole)),
            "success": float(np.mean(wins)),
            "auc": auc(c_seen, c_unseen),
            "unseen_trusted": float((c_unseen > 0.5).mean()),
            "seen_trusted": float((c_seen > 0.5).mean()),
            "beta": series[0],
            "roc": roc(c_seen, c_unseen),
        }
    return out


def authors_return_table(per_seed: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Means, per-seed values and the claims of the authors' rows (empty: seeds without them)."""
    if not per_seed or not all(m in r for r in per_seed for m in AUTHORS_MODELS):
        return {}
    values = {m: {k: [float(r[m][k]) for r in per_seed] for k in KEYS} for m in AUTHORS_MODELS}
    ours, drop = values["authors"], values["authors_dropout"]
    return {
        "means": {m: {k: float(np.mean(v)) for k, v in values[m].items()} for m in AUTHORS_MODELS},
        "per_seed": values,
        "beta": {m: per_seed[0][m]["beta"] for m in AUTHORS_MODELS},
        "roc": {m: per_seed[0][m]["roc"] for m in AUTHORS_MODELS},
        "trust_threshold": 0.5,
        "claims": {
            "authors_beta_above_dropout": paired(ours["mean_beta"], drop["mean_beta"], "greater"),
            "authors_auc_above_dropout": paired(ours["auc"], drop["auc"], "greater"),
            "authors_keeps_most_control": against(ours["mean_beta"], "greater", 0.5),
        },
    }
