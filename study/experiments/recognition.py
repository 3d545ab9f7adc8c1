"""Recognition (paper Fig. 6): the person leads for 0.5 s, the robot finishes alone.

Three goals (soup can, notepad, tape), 3 or 5 demonstrations each, which end
*at* the goal (within :data:`DEMO_TOLERANCE`, not at the 2 cm success radius,
so neither learner is measured at a floor set by the tolerance). The learned
assistant and DAgger are fit with the same recipe on the same demonstrations;
at test time the participant pushes for 0.5 s of input, then lets go, and the
robot moves alone for the rest of an 8 s trial. Measured: the distance
between the goal and the hand at the end [m], averaged over the three goals,
one value per seed and model and number of demonstrations.

Beside sari's learned assistant and DAgger, the authors' recipe
(:mod:`assist.authors`): their Ours (``authors``) and their behaviour cloning on
the start and current pose (``authors_bc``), untuned, each scaled by
:data:`AUTHORS_E1_GAIN` once the robot acts alone, as their E1 script scales
its policy.

Every model is also tested under the authors' own simulated human
(:mod:`study.experiments.authors_human`): a joint-space proportional
controller that leads for 0.5 s from a randomised home pose, then the robot
alone; those rows are ``final_error_m_authors_human`` and their claims carry
the prefix ``authors_human_``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from assist.authors import AuthorsAssistant
from assist.base import Assistant
from assist.dagger import DAgger, DaggerConfig
from assist.sari import SariAssistant, SariConfig
from study.experiments.authors_human import Hands, JointLead, RandomHome
from study.experiments.claims import paired
from study.experiments.learner_settings import authors_config, configs
from study.experiments.scripted import Autonomous, LeadThenLetGo, record_demos
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.trial.tasks import get_task

if TYPE_CHECKING:
    from robot.scene import Scene

GOALS = ("soup_can", "notepad", "tape")
DEMO_TOLERANCE = 0.002
"""Distance to the goal at which a demonstration ends [m] (the tasks' success radius is 2 cm)."""
HORIZON = 8.0
"""Length of a test trial [s]."""
AUTHORS_E1_GAIN = 4.0
"""Factor on the authors' policies when the robot acts alone (their E1 script's)."""
MODELS = ("sari", "dagger", "authors", "authors_bc")
"""The rows of the table."""
PERSON = SimulatedConfig(sigma=0.1, delay=0.0)
"""The participant who demonstrates and leads."""


def record_goal_demos(scene: Any, n: int, rng: np.random.Generator) -> dict[str, list[Any]]:
    """``n`` demonstrations per goal that end at the goal (:data:`DEMO_TOLERANCE`)."""
    return {
        g: record_demos(
            scene,
            dataclasses.replace(get_task(g), tolerance=DEMO_TOLERANCE, timeout=12.0),
            n,
            PERSON,
            rng,
        )
        for g in GOALS
    }


def errors_after_lead(scene: Any, model: Assistant, test_seeds: Any) -> list[float]:
    """Final distance to each goal [m]: the person leads for 0.5 s, the robot goes on alone."""
    from robot.safety import SafetyFilter
    from study.trial.loop import run_trial

    errs = []
    for g, ts in zip(GOALS, test_seeds, strict=True):
        # a task that never "succeeds": run the full horizon, then measure
        task = dataclasses.replace(get_task(g), tolerance=0.0, timeout=HORIZON)
        lead = LeadThenLetGo(SimulatedParticipant(PERSON))
        result = run_trial(
            scene, task, lead, Autonomous(model), SafetyFilter(), rng=np.random.default_rng(int(ts))
        )
        errs.append(result.final_error_m)
    return errs


def errors_after_authors_lead(scene: Any, model: Assistant, test_seeds: Any) -> list[float]:
    """Final distance to each goal [m] under the authors' human (random home, joint lead)."""
    from robot.safety import SafetyFilter
    from study.trial.loop import run_trial

    errs = []
    for g, ts in zip(GOALS, test_seeds, strict=True):
        task = dataclasses.replace(get_task(g), tolerance=0.0, timeout=HORIZON)
        home, noise = (np.random.default_rng([int(ts), k]) for k in (7, 8))
        person = JointLead(model, scene.goal_configuration(g), noise, scene.panda.dt)
        result = run_trial(
            cast("Scene", RandomHome(scene, home)),  # the scene, its resets randomised
            task,
            Hands(),
            person,
            SafetyFilter(),
            rng=np.random.default_rng(int(ts)),
        )
        errs.append(result.final_error_m)
    return errs


def final_error(scene: Any, config: SariConfig | DaggerConfig, rng: np.random.Generator) -> float:
    """The tuning objective of ``sari tune sari|dagger``: mean final distance with 3 demos [m]."""
    demos = record_goal_demos(scene, 3, rng)
    model: Assistant = SariAssistant(config) if isinstance(config, SariConfig) else DAgger(config)
    model.fit([d for g in GOALS for d in demos[g]])
    return float(np.mean(errors_after_lead(scene, model, rng.integers(2**31, size=len(GOALS)))))


def recognition_seed(seed: int, quick: bool = False) -> dict[str, Any]:
    """One independent seed: final distance per model and number of demonstrations [m]."""
    from robot.scene import Scene

    rng = np.random.default_rng([seed, 1])
    errors: dict[str, dict[str, list[float]]] = {m: {} for m in MODELS}
    theirs_human: dict[str, dict[str, list[float]]] = {m: {} for m in MODELS}
    with Scene() as scene:
        demos = record_goal_demos(scene, 5, rng)
        test_seeds = rng.integers(2**31, size=len(GOALS))
        for n in (3, 5):
            data = [d for g in GOALS for d in demos[g][:n]]
            sari_config, dagger_config = configs(seed, quick)
            theirs = dataclasses.replace(authors_config(seed, quick), gain=AUTHORS_E1_GAIN)
            models: dict[str, Assistant] = {
                "sari": SariAssistant(sari_config),
                "dagger": DAgger(dagger_config),
                "authors": AuthorsAssistant(theirs),
                "authors_bc": AuthorsAssistant(dataclasses.replace(theirs, policy="state")),
            }
            for name, model in models.items():
                model.fit(data)
                errors[name][str(n)] = errors_after_lead(scene, model, test_seeds)
                theirs_human[name][str(n)] = errors_after_authors_lead(scene, model, test_seeds)
    return {"seed": seed, "errors": errors, "errors_authors_human": theirs_human}


def recognition_table(per_seed: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Means, per-seed values and the claims of Fig. 6."""
    err = _per_seed(per_seed, "errors")
    table: dict[str, Any] = {
        "final_error_m": _means(err),
        "per_seed": [r["errors"] for r in per_seed],
        "claims": {**_sari_claims(err), **_authors_claims(err)},
    }
    if all("errors_authors_human" in r for r in per_seed):  # seeds recorded before: none
        human = _per_seed(per_seed, "errors_authors_human")
        table["final_error_m_authors_human"] = _means(human)
        table["per_seed_authors_human"] = [r["errors_authors_human"] for r in per_seed]
        both = {**_sari_claims(human), **_authors_claims(human)}
        table["claims"].update({f"authors_human_{k}": v for k, v in both.items()})
    return table


def _per_seed(per_seed: Sequence[dict[str, Any]], key: str) -> dict[str, dict[str, list[float]]]:
    """Mean error over the goals per model, number of demonstrations and seed."""
    return {
        m: {n: [float(np.mean(r[key][m][n])) for r in per_seed] for n in ("3", "5")}
        for m in MODELS
        if all(m in r[key] for r in per_seed)
    }


def _means(err: dict[str, dict[str, list[float]]]) -> dict[str, dict[str, float]]:
    return {m: {n: float(np.mean(v)) for n, v in d.items()} for m, d in err.items()}


def _sari_claims(err: dict[str, dict[str, list[float]]]) -> dict[str, Any]:
    """The claims of Fig. 6 for sari's learned assistant against DAgger."""
    return {
        "sari_below_dagger_at_3": paired(err["sari"]["3"], err["dagger"]["3"], "less"),
        "sari_below_dagger_at_5": paired(err["sari"]["5"], err["dagger"]["5"], "less"),
        "sari_improves_with_demos": paired(err["sari"]["5"], err["sari"]["3"], "less"),
    }


def _authors_claims(err: dict[str, dict[str, list[float]]]) -> dict[str, Any]:
    """The same claims of the authors' recipe (seeds recorded before it had none)."""
    if "authors" not in err:
        return {}
    a, bc = err["authors"], err["authors_bc"]
    return {
        "authors_below_bc_at_3": paired(a["3"], bc["3"], "less"),
        "authors_below_bc_at_5": paired(a["5"], bc["5"], "less"),
        "authors_improves_with_demos": paired(a["5"], a["3"], "less"),
    }
