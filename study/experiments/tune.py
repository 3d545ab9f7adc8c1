"""``sari tune``: the same search budget for every method, on tuning seeds only.

Each method searches its own hyperparameters (:data:`SPACES`) with the same
number of trials: trial 0 is the shipped default, the others are drawn at
random from the space (a seeded generator, so the search is reproducible).
Every trial is scored on the tuning seeds (:data:`~study.experiments.seeds.TUNING_SEEDS`),
never on evaluation seeds, by the method's objective (lower is better):

- ``sari``, ``dagger``: the recognition task (E1) with 3 demonstrations per
  goal, the mean final distance to the goal after the person lets go [m]. The
  shared recipe is not searched (it is one recipe); each searches what is its own.
- ``dropout``: one minus the AUC of its confidence, seen deviated glass trials
  against unseen behaviour (E2's calibration data).
- ``bayes``: human effort on the known goals (notepad, tape) with a simulated
  participant, as in the study's first phase.

The chosen values (lowest mean score) are written with the whole search log.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from study.experiments.seeds import TUNING_SEEDS, worker_init
from study.protocol.assistants import learner_config
from study.protocol.kinds import Goals, kind_of

Scorer = Callable[[Any, dict[str, Any], int, Any], float]
"""The objective of one configuration: (scene, params, tuning seed, generator) to a score."""

METHODS = ("bayes", "dagger", "dropout", "sari")

# name: (kind, low, high): "log" and "uniform" floats, "int" integers, "choice" a list
SPACES: dict[str, dict[str, tuple[Any, ...]]] = {
    "bayes": {
        "rationality": ("log", 5.0, 200.0),
        "confidence_full": ("uniform", 0.6, 0.99),
        "beta_max": ("uniform", 0.5, 1.0),
    },
    "dagger": {
        "hidden": ("choice", 64, 128, 256),
        "history": ("choice", False, True),
        "dropout": ("choice", 0.0, 0.1),
    },
    "dropout": {
        "dropout": ("uniform", 0.05, 0.3),
        "samples": ("choice", 5, 10, 20),
    },
    "sari": {
        "latent": ("choice", 2, 4, 8),
        "kl_weight": ("log", 1e-4, 1e-2),
        "earlier_prefix": ("uniform", 0.0, 0.8),
    },
}


def draw(space: dict[str, tuple[Any, ...]], rng: np.random.Generator) -> dict[str, Any]:
    """One random configuration of ``space``."""
    out: dict[str, Any] = {}
    for name, (kind, *args) in space.items():
        if kind == "log":
            out[name] = float(math.exp(rng.uniform(math.log(args[0]), math.log(args[1]))))
        elif kind == "uniform":
            out[name] = float(rng.uniform(args[0], args[1]))
        else:
            pick = args[int(rng.integers(len(args)))]
            out[name] = pick.item() if hasattr(pick, "item") else pick
    return out


def defaults(method: str) -> dict[str, Any]:
    """The shipped values of ``method``'s searched hyperparameters."""
    shipped = METHODS_TABLE[method].shipped
    if shipped is not None:
        return shipped()
    from assist.recipe_config import flat

    cls = kind_of(method).recipe("sari").config_class()
    if cls is None:  # pragma: no cover - every tuned kind has a config
        raise ValueError(f"{method}: no config to tune")
    values = flat(cls())
    return {name: values[name] for name in SPACES[method]}


def _bayes_effort(scene: Any, params: dict[str, Any], seed: int, rng: Any) -> float:
    """Human effort with Bayes on the known goals (notepad, tape), 2 trials each."""
    from robot.safety import SafetyFilter
    from study.people.config import SimulatedConfig
    from study.people.simulated import SimulatedParticipant
    from study.run.kinematics import PandaKinematics
    from study.trial.loop import run_trial
    from study.trial.tasks import get_task

    goals = ["notepad", "tape"]
    row = kind_of("bayes").recipe("sari")
    site = Goals(
        np.array([scene.target(g) for g in goals]),
        goals,
        PandaKinematics(scene.panda),
        scene.panda.dt,
    )
    bayes = row.build(learner_config("bayes", params), site)
    efforts = []
    for g in goals:
        seeds = rng.integers(2**31, size=2)
        nobody = kind_of("noassist").recipe("sari").build(None)
        runs = {}
        for name, model in (("noassist", nobody), ("bayes", bayes)):
            runs[name] = [
                run_trial(
                    scene,
                    get_task(g),
                    SimulatedParticipant(SimulatedConfig()),
                    model,
                    SafetyFilter(),
                    rng=np.random.default_rng(int(s)),
                )
                for s in seeds
            ]
        ref = float(np.mean([r.duration_s for r in runs["noassist"]]))
        efforts += [r.metrics(ref)["effort"] for r in runs["bayes"]]
    return float(np.mean(efforts))


def _dropout_auc(scene: Any, params: dict[str, Any], seed: int, rng: Any) -> float:
    """One minus the AUC of Dropout's confidence, seen deviated glass trials vs unseen."""
    from study.experiments.returning import dropout_auc

    return 1.0 - dropout_auc(scene, learner_config("dropout", {"seed": seed}), params, rng)


def _dropout_shipped() -> dict[str, Any]:
    from assist.dropout import DEFAULT_DROPOUT, DEFAULT_SAMPLES

    return {"dropout": DEFAULT_DROPOUT, "samples": DEFAULT_SAMPLES}


def _final_error(method: str) -> Scorer:
    """E1's mean final distance with 3 demonstrations per goal, for ``method``'s config."""

    def scorer(scene: Any, params: dict[str, Any], seed: int, rng: Any) -> float:
        from study.experiments.recognition import final_error

        return final_error(scene, learner_config(method, {"seed": seed}, params), rng)

    return scorer


def score(method: str, params: dict[str, Any], seed: int) -> float:
    """The objective of one configuration on one tuning seed (lower is better)."""
    from robot.scene import Scene

    rng = np.random.default_rng([seed, 9])
    with Scene() as scene:
        return METHODS_TABLE[method].score(scene, params, seed, rng)


def _job(job: tuple[str, dict[str, Any], int]) -> float:
    return score(*job)


def tune(
    method: str, trials: int = 8, seeds: Sequence[int] = TUNING_SEEDS[:3], workers: int = 2
) -> dict[str, Any]:
    """Search ``method``'s hyperparameters; the search log and the chosen values."""
    from study.errors import UsageError

    if method not in METHODS:
        raise UsageError(f"unknown method {method!r} (known: {', '.join(METHODS)})")
    if trials < 1:
        raise UsageError(f"--trials must be >= 1, got {trials}")
    bad = sorted(set(seeds) - set(TUNING_SEEDS))
    if bad:
        raise UsageError(f"tuning seeds must be among {list(TUNING_SEEDS)}, got {bad}")
    rng = np.random.default_rng([11, METHODS.index(method)])
    configs = [defaults(method)] + [draw(SPACES[method], rng) for _ in range(trials - 1)]
    jobs = [(method, c, s) for c in configs for s in seeds]
    t0 = time.perf_counter()
    if workers <= 1:
        worker_init()
        scores = [_job(j) for j in jobs]
    else:
        with mp.get_context("spawn").Pool(workers, initializer=worker_init) as pool:
            scores = pool.map(_job, jobs)
    log: list[dict[str, Any]] = []
    for i, config in enumerate(configs):
        per_seed = scores[i * len(seeds) : (i + 1) * len(seeds)]
        log.append(
            {"trial": i, "params": config, "score": float(np.mean(per_seed)), "per_seed": per_seed}
        )
    best = min(log, key=lambda r: r["score"])
    return {
        "method": method,
        "trials": trials,
        "tuning_seeds": list(seeds),
        "objective": OBJECTIVES[method],
        "space": {k: list(v) for k, v in SPACES[method].items()},
        "log": log,
        "chosen": best["params"],
        "chosen_trial": best["trial"],
        "wall_s": round(time.perf_counter() - t0, 1),
    }


OBJECTIVES = {
    "bayes": "mean human effort on notepad and tape (2 trials each per seed), lower is better",
    "dagger": "E1 mean final distance to the goal with 3 demonstrations per goal [m]",
    "dropout": "1 - AUC of the confidence, seen deviated glass trials vs unseen behaviour",
    "sari": "E1 mean final distance to the goal with 3 demonstrations per goal [m]",
}


@dataclass(frozen=True)
class Method:
    """How one kind is tuned.

    Attributes:
        score: The objective of a configuration on one seed (scene, params, seed, rng).
        shipped: The shipped values of the searched hyperparameters (None: the
            kind's config defaults, :data:`study.protocol.kinds.ASSISTANT_KINDS`).
    """

    score: Scorer
    shipped: Callable[[], dict[str, Any]] | None = None


METHODS_TABLE: dict[str, Method] = {
    "bayes": Method(_bayes_effort),
    "dagger": Method(_final_error("dagger")),
    "dropout": Method(_dropout_auc, _dropout_shipped),
    "sari": Method(_final_error("sari")),
}
"""Each tuned kind's objective (:data:`OBJECTIVES`, :data:`SPACES`)."""
