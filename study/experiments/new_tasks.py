"""New tasks and noisy humans (paper Fig. 8, 9): the seen drawer and the unseen soup can.

The learned assistant is fit on five drawer openings. Fig. 8: the participant
alternates between the drawer and the soup can (never seen) at the paper's
noise :data:`FIG8_SIGMA`; effort with the assistant is compared to No Assist
on each. Fig. 9: the participant only opens the drawer, at every noise level
of :data:`SIGMAS`. The new task at every noise level
is this harness's extension, reported apart (``extension``). Effort is input
time over the mean No-Assist duration of that task, seed and noise level.

The authors' Ours (:mod:`assist.authors`, untuned: their blend ``beta = C``
after a 2 s human-only start) is a row of the same seeds, fit on the same
demonstrations and tested on the same trials; the authors' own effort measure
(``authors_effort``, :mod:`analysis.authors_effort`) is reported beside the
time-based one for every row.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from assist.authors import AuthorsAssistant, AuthorsConfig
from assist.base import Assistant, NoAssist
from assist.sari import SariAssistant
from study.experiments.claims import all_of, paired
from study.experiments.learner_settings import configs
from study.experiments.scripted import record_demos
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.trial.tasks import get_task

SIGMAS = (0.05, 0.1, 0.2, 0.3)
"""Noise levels of the Fig. 9 sweep [full joystick deflection]."""

SEEN, NEW = "drawer", "soup_can"
FIG8_SIGMA = 0.1
"""Noise of the alternating trials of Fig. 8 [full deflection] (the demonstrations' own)."""
REPS = 2
"""Trials per task, model and noise level in each seed."""
NEW_MARGIN = 0.1
"""Non-inferiority margin of the new task's effort (assisted minus No Assist), in effort units."""
MODELS = ("noassist", "sari", "authors")
"""The rows of the table (seeds recorded before the authors' row have the first two)."""
MEASURES = {"effort": "effort", "success": "success", "authors_effort": "authors_effort"}
"""Per-seed measure: the trial metric it averages."""


def _effort(scene: Any, tasks: Sequence[str], sigma: float, model: Assistant, seed: int) -> Any:
    from robot.safety import SafetyFilter
    from study.trial.loop import run_trial

    person = SimulatedParticipant(SimulatedConfig(sigma=sigma))
    rng = np.random.default_rng([seed, 5, round(sigma * 1000), len(tasks)])
    runs: dict[str, list[Any]] = {t: [] for t in tasks}
    for _ in range(REPS):
        for task in tasks:  # the participant alternates when there are two
            runs[task].append(
                run_trial(scene, get_task(task), person, model, SafetyFilter(), rng=rng)
            )
    return runs


def new_tasks_seed(seed: int, quick: bool = False) -> dict[str, Any]:
    """One independent seed: effort and success per figure, task, model and noise."""
    from robot.scene import Scene

    rng = np.random.default_rng([seed, 4])
    out: dict[str, Any] = {"seed": seed, **{kind: {} for kind in MEASURES}}
    sigmas = (SIGMAS[0], SIGMAS[-1]) if quick else SIGMAS
    with Scene() as scene:
        demos = record_demos(scene, SEEN, 5, SimulatedConfig(sigma=0.1), rng)
        # One fit only, so even a quick run trains it fully: a short fit makes a
        # slower, less confident helper that a participant pushes along.
        sari = SariAssistant(configs(seed, quick=False)[0])
        sari.fit(demos)
        theirs = AuthorsAssistant(AuthorsConfig(seed=seed))
        theirs.fit(demos)
        models: dict[str, Assistant] = {"noassist": NoAssist(), "sari": sari, "authors": theirs}
        plan: list[tuple[str, float, tuple[str, ...]]] = [("fig8", FIG8_SIGMA, (SEEN, NEW))]
        plan += [("fig9", s, (SEEN,)) for s in sigmas]
        plan += [("extension", s, (NEW,)) for s in sigmas]
        for figure, sigma, tasks in plan:
            # each model's trials draw from their own stream: a row added leaves the others
            runs = {n: _effort(scene, tasks, sigma, m, seed) for n, m in models.items()}
            for task in tasks:
                key = "seen" if task == SEEN else "new"
                base = [r for r in runs["noassist"][task] if r.success]
                reference = float(np.mean([r.duration_s for r in base])) if base else float("nan")
                for name in models:
                    metrics = [r.metrics(reference) for r in runs[name][task]]
                    for kind, metric in MEASURES.items():
                        slot = (
                            out[kind]
                            .setdefault(figure, {})
                            .setdefault(key, {})
                            .setdefault(name, {})
                        )
                        slot[str(sigma)] = float(np.mean([m[metric] for m in metrics]))
    return out


def new_tasks_table(per_seed: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Means, per-seed values and the claims (Fig. 8, Fig. 9; the extension apart)."""

    def column(kind: str, figure: str, key: str, name: str, sigma: str) -> list[float]:
        return [float(r[kind][figure][key][name][sigma]) for r in per_seed]

    sig = list(per_seed[0]["effort"]["fig9"]["seen"]["sari"])
    mean = {
        kind: {
            fig: {
                key: {
                    name: {s: float(np.mean(column(kind, fig, key, name, s))) for s in by_sigma}
                    for name, by_sigma in by_name.items()
                }
                for key, by_name in by_key.items()
            }
            for fig, by_key in per_seed[0][kind].items()
        }
        for kind in MEASURES
        if kind in per_seed[0]
    }

    def eff(fig: str, key: str, name: str, s: str) -> list[float]:
        return column("effort", fig, key, name, s)

    parts = {
        m: _claims(eff, m, sig) for m in MODELS[1:] if m in per_seed[0]["effort"]["fig8"]["seen"]
    }
    claims, fig9, ext = parts["sari"]
    table: dict[str, Any] = {
        "effort": mean["effort"],
        "success": mean["success"],
        "sigmas": [float(s) for s in sig],
        "fig8_sigma": FIG8_SIGMA,
        "new_margin": NEW_MARGIN,
        "per_seed": [{k: r[k] for k in MEASURES if k in r} for r in per_seed],
        "claims": claims,
        "extension": {
            "claims": {"new_effort_no_worse_at_every_sigma": all_of(ext)},
            "parts": ext,
        },
        "fig9_parts": fig9,
    }
    if "authors" in parts:  # seeds recorded before the authors' row have none
        theirs, fig9_a, ext_a = parts["authors"]
        table["authors_effort"] = mean["authors_effort"]
        table["claims"].update({f"authors_{k}": v for k, v in theirs.items()})
        table["extension"]["claims"]["authors_new_effort_no_worse_at_every_sigma"] = all_of(ext_a)
        table["extension"]["authors_parts"] = ext_a
        table["authors_fig9_parts"] = fig9_a
    return table


def _claims(eff: Any, name: str, sig: Sequence[str]) -> tuple[dict[str, Any], ...]:
    """The claims of Fig. 8 and 9 for model ``name``, the Fig. 9 parts and the extension's."""
    f8 = str(FIG8_SIGMA)
    fig9 = {
        f"sigma_{s}": paired(
            eff("fig9", "seen", name, s), eff("fig9", "seen", "noassist", s), "less"
        )
        for s in sig
    }
    ext = {
        f"sigma_{s}": paired(
            eff("extension", "new", name, s),
            eff("extension", "new", "noassist", s),
            "less",
            NEW_MARGIN,
        )
        for s in sig
    }
    claims = {
        "fig8_seen_effort_below_noassist": paired(
            eff("fig8", "seen", name, f8), eff("fig8", "seen", "noassist", f8), "less"
        ),
        "fig8_new_effort_no_worse_than_noassist": paired(
            eff("fig8", "new", name, f8),
            eff("fig8", "new", "noassist", f8),
            "less",
            NEW_MARGIN,
        ),
        "fig9_seen_effort_below_noassist_at_every_sigma": all_of(fig9),
    }
    return claims, fig9, ext
