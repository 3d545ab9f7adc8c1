"""The paper's three simulation experiments (Fig. 6-9), with simulated participants.

- ``recognition`` (Fig. 6): three goals (soup can, notepad, tape), 3 or 5
  demonstrations each; at test the participant leads for 0.5 s of input and
  lets go, and the robot finishes alone. Measure: final distance to the goal
  after 8 s, for the learned assistant and DAgger.
- ``return`` (Fig. 7): lifting the glass, seen 5 times; the participant keeps
  pushing throughout (shared control the whole time). Measure: beta over time
  and its mean, for the learned assistant and DropoutDAgger.
- ``new-tasks`` (Fig. 8, 9): the drawer seen 5 times, the soup can never;
  the participant alternates between them at several noise levels. Measure:
  effort (input time over the No-Assist mean completion time of that task and
  noise level) and success, for the learned assistant and No Assist.

Every seed is independent (its own demonstrations, training and tests) and is
run in its own spawned worker process; results are means over seeds.
"""

from __future__ import annotations

import dataclasses
import functools
import multiprocessing as mp
import os
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from assist.base import Assistant, NoAssist
from assist.dagger import DAgger, DaggerConfig, DropoutDAgger
from assist.data import Interaction
from assist.sari import SariAssistant, SariConfig
from study.interface import IDLE, JoystickCommand, Observation, Participant
from study.participants import SimulatedConfig, SimulatedParticipant
from study.tasks import Task, get_task

EXPERIMENTS = ("recognition", "return", "new-tasks")
SIGMAS = (0.05, 0.1, 0.2, 0.3)
DROPOUT_QUANTILES = (0.5, 0.8, 0.95)
"""Thresholds of DropoutDAgger tried in ``return``, as quantiles of its training spread
(0.95, its default, is the one the claim compares against)."""
"""Noise levels of ``new-tasks`` [full joystick deflection]."""


class LeadThenLetGo(Participant):
    """A participant who pushes for ``lead`` seconds of input, then lets go for good."""

    def __init__(self, inner: Participant, lead: float = 0.5, dt: float = 0.02) -> None:
        self.inner, self.lead_steps = inner, round(lead / dt)
        self.pushed = 0

    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Start a trial."""
        self.inner.reset(task, rng)
        self.pushed = 0

    def command(self, obs: Observation) -> JoystickCommand:
        """The inner participant's command until the lead is used up, then nothing."""
        if self.pushed >= self.lead_steps:
            return IDLE
        cmd = self.inner.command(obs)
        if cmd.active:
            self.pushed += 1
        return cmd


class Autonomous(Assistant):
    """Wraps an assistant: human-only while the human pushes, full autonomy once they stop."""

    def __init__(self, inner: Assistant) -> None:
        self.inner = inner
        self.name = f"{inner.name}-autonomous"
        self.started = False

    def reset(self) -> None:
        """Start a trial."""
        self.inner.reset()
        self.started = False

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """The inner action at beta 0 while there is input, at beta 1 after the lead."""
        a_r, _ = self.inner.act(q, a_h)
        active = bool(np.any(a_h != 0.0))
        self.started = self.started or active
        return a_r, 1.0 if (self.started and not active) else 0.0


def _configs(seed: int, quick: bool) -> tuple[SariConfig, DaggerConfig]:
    """Training settings of the learners for one seed (``quick``: fewer steps, for smoke runs)."""
    sari, dagger = SariConfig(seed=seed), DaggerConfig(seed=seed)
    if quick:
        sari = dataclasses.replace(sari, steps=900, disc_steps=500, warm_steps=150)
        dagger = dataclasses.replace(dagger, steps=700)
    return sari, dagger


def _worker_init() -> None:
    import torch

    torch.set_num_threads(1)


def _map(
    fn: Callable[[int], dict[str, Any]], seeds: Sequence[int], workers: int
) -> list[dict[str, Any]]:
    if workers <= 1 or len(seeds) <= 1:
        _worker_init()
        return [fn(s) for s in seeds]
    ctx = mp.get_context("spawn")
    with ctx.Pool(min(workers, len(seeds)), initializer=_worker_init) as pool:
        return pool.map(fn, seeds)


def _demos(
    scene: Any, task: str, n: int, config: SimulatedConfig, rng: np.random.Generator
) -> list[Interaction]:
    from robot.safety import SafetyFilter
    from study.trial import run_trial

    out = []
    for _ in range(n):
        result = run_trial(
            scene, get_task(task), SimulatedParticipant(config), NoAssist(), SafetyFilter(), rng=rng
        )
        out.append(result.interaction())
    return out


# ---------------------------------------------------------------------- recognition
def _recognition_seed(seed: int, quick: bool = False) -> dict[str, Any]:
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.trial import run_trial

    goals = ("soup_can", "notepad", "tape")
    rng = np.random.default_rng([seed, 1])
    config = SimulatedConfig(sigma=0.1, delay=0.0)
    errors: dict[str, dict[str, list[float]]] = {"sari": {}, "dagger": {}}
    with Scene() as scene:
        demos = {g: _demos(scene, g, 5, config, rng) for g in goals}
        for n in (3, 5):
            data = [d for g in goals for d in demos[g][:n]]
            sari_config, dagger_config = _configs(seed, quick)
            models: dict[str, Assistant] = {
                "sari": SariAssistant(sari_config),
                "dagger": DAgger(dagger_config),
            }
            for name, model in models.items():
                model.fit(data)
                errs = []
                for g in goals:
                    # a task that never "succeeds": run the full horizon, then measure
                    task = dataclasses.replace(get_task(g), tolerance=0.0, timeout=8.0)
                    lead = LeadThenLetGo(SimulatedParticipant(config))
                    result = run_trial(
                        scene, task, lead, Autonomous(model), SafetyFilter(), rng=rng
                    )
                    errs.append(result.final_error_m)
                errors[name][str(n)] = errs
    return {"seed": seed, "errors": errors}


# ---------------------------------------------------------------------- return
def _return_seed(seed: int, quick: bool = False) -> dict[str, Any]:
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.trial import run_trial

    rng = np.random.default_rng([seed, 2])
    demo_config = SimulatedConfig(sigma=0.1)
    # shared control throughout: this participant never lets go to watch
    pushing = dataclasses.replace(demo_config, probe_after=1e6, probe_max=1e6)
    out: dict[str, Any] = {"seed": seed, "beta": {}, "mean_beta": {}, "success": {}}
    with Scene() as scene:
        demos = _demos(scene, "glass", 5, demo_config, rng)
        sari_config, dagger_config = _configs(seed, quick)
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


# ---------------------------------------------------------------------- new tasks
def _new_tasks_seed(seed: int, quick: bool = False) -> dict[str, Any]:
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.trial import run_trial

    rng = np.random.default_rng([seed, 4])
    seen, new = "drawer", "soup_can"
    reps = 2
    out: dict[str, Any] = {"seed": seed, "effort": {}, "success": {}}
    with Scene() as scene:
        demos = _demos(scene, seen, 5, SimulatedConfig(sigma=0.1), rng)
        # One fit only, so even a quick run trains it fully: a short fit makes a
        # slower, less confident helper that a participant pushes along.
        sari = SariAssistant(_configs(seed, quick=False)[0])
        sari.fit(demos)
        for sigma in (SIGMAS[0], SIGMAS[-1]) if quick else SIGMAS:
            config = SimulatedConfig(sigma=sigma)
            results: dict[str, dict[str, list[Any]]] = {}
            for name, model in (("noassist", NoAssist()), ("sari", sari)):
                person = SimulatedParticipant(config)
                trial_rng = np.random.default_rng([seed, 5, round(sigma * 1000)])
                runs: dict[str, list[Any]] = {seen: [], new: []}
                for _ in range(reps):
                    for task in (seen, new):  # the participant alternates
                        runs[task].append(
                            run_trial(
                                scene, get_task(task), person, model, SafetyFilter(), rng=trial_rng
                            )
                        )
                results[name] = runs
            for task, key in ((seen, "seen"), (new, "new")):
                base = [r for r in results["noassist"][task] if r.success]
                reference = float(np.mean([r.duration_s for r in base])) if base else float("nan")
                for name in ("noassist", "sari"):
                    efforts = [r.metrics(reference)["effort"] for r in results[name][task]]
                    wins = [r.success for r in results[name][task]]
                    out["effort"].setdefault(key, {}).setdefault(name, {})[str(sigma)] = float(
                        np.mean(efforts)
                    )
                    out["success"].setdefault(key, {}).setdefault(name, {})[str(sigma)] = float(
                        np.mean(wins)
                    )
    return out


# ---------------------------------------------------------------------- driver
def _mean_nested(items: Sequence[Any]) -> Any:
    """Mean over seeds of equally shaped nested dicts of numbers (lists are averaged first)."""
    first = items[0]
    if isinstance(first, dict):
        return {k: _mean_nested([it[k] for it in items]) for k in first}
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
    fn = {"recognition": _recognition_seed, "return": _return_seed, "new-tasks": _new_tasks_seed}[
        name
    ]
    per_seed = _map(functools.partial(fn, quick=quick), list(range(seeds)), workers)
    table: dict[str, Any] = {"experiment": name, "seeds": seeds, "quick": quick}
    if name == "recognition":
        table["final_error_m"] = _mean_nested([r["errors"] for r in per_seed])
        table["per_seed"] = [r["errors"] for r in per_seed]
    elif name == "return":
        table["mean_beta"] = _mean_nested([r["mean_beta"] for r in per_seed])
        table["success"] = _mean_nested([r["success"] for r in per_seed])
        table["beta"] = per_seed[0]["beta"]
        table["dt"] = 0.02
    else:
        table["effort"] = _mean_nested([r["effort"] for r in per_seed])
        table["success"] = _mean_nested([r["success"] for r in per_seed])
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
