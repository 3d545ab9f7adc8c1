"""Benchmarks behind ``sari bench``: each returns a JSON-ready dict."""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Sequence

import numpy as np

from assist.base import Assistant, NoAssist
from assist.data import Interaction
from assist.sari import SariAssistant
from robot.panda import CONTROL_DT, PHYSICS_SUBSTEPS
from robot.safety import FilterState, SafetyFilter
from robot.scene import Scene
from study.bench_safety import bench_safety
from study.participants import SimulatedParticipant
from study.reach import Waypoint, demo_waypoints, scripted_reach
from study.tasks import TASKS, get_task
from study.trial import run_trial


def machine() -> dict[str, object]:
    """What the numbers were measured on."""
    return {
        "cpus": os.cpu_count(),
        "machine": platform.machine(),
        "python": platform.python_version(),
    }


def _all_waypoints(scene: Scene) -> list[Waypoint]:
    names = ("notepad", "tape", "soup_can", "cup", "glass", "drawer")
    return [Waypoint(tuple(scene.target(n)), n, timeout=5.0) for n in names] + demo_waypoints(scene)


def recorded_states(n: int, seed: int = 0) -> list[tuple[FilterState, np.ndarray]]:
    """Filter inputs recorded from scripted reaches in the physics scene.

    The recorded commands are perturbed (a random scale up to 4x and noise) so
    that velocity, acceleration and table rows all bind in a fair share of the
    samples, as they do under a noisy participant.
    """
    rng = np.random.default_rng(seed)
    out: list[tuple[FilterState, np.ndarray]] = []
    with Scene() as scene:
        flt = SafetyFilter()
        while len(out) < n:
            scene.reset()
            log = scripted_reach(scene, flt, _all_waypoints(scene))
            # Replay the log to rebuild each step's filter state.
            scene.reset()
            a_prev = np.zeros(7)
            for cmd, safe in zip(log.command, log.safe, strict=True):
                state = scene.panda.filter_state(a_prev)
                scale = rng.choice([1.0, 1.0, 2.0, 4.0])
                out.append((state, cmd * scale + rng.normal(0.0, 0.05, 7)))
                scene.panda.apply(safe)
                a_prev = safe
                if len(out) >= n:
                    break
    return out


def bench_safety_recorded(n: int = 10_000, seed: int = 0) -> dict[str, object]:
    """``sari bench safety``: the filter on states recorded in the physics scene."""
    result = bench_safety(n=n, seed=seed, states=recorded_states(n, seed))
    return {**result, "states": "recorded", "machine": machine()}


def bench_sim(steps: int = 5000, repeats: int = 3) -> dict[str, object]:
    """``sari bench sim``: control steps per second of the physics and the safety filter.

    The scripted reach (every task target, then the demo's push into the table
    and the drawer) is first recorded once with its Cartesian controller; the
    timed loop replays its joint-velocity commands through the filter and the
    physics (``filter_state``, ``filter``, ``apply``), ``steps`` steps per
    repetition. ``closed_loop_*`` times the same reach with the controller in
    the loop, i.e. what a participant model adds. The best of ``repeats`` runs
    is reported, as the machine's background noise only ever slows a run.
    """
    with Scene() as scene:
        flt = SafetyFilter()
        scene.reset()
        commands = scripted_reach(scene, flt, _all_waypoints(scene)).command
        open_loop: list[float] = []
        for _ in range(repeats):
            done, wall = 0, 0.0
            while done < steps:
                scene.reset()
                panda, a_prev = scene.panda, np.zeros(7)
                t0 = time.perf_counter()
                for cmd in commands:
                    a_prev = flt(panda.filter_state(a_prev), cmd).command
                    panda.apply(a_prev)
                wall += time.perf_counter() - t0
                done += len(commands)
            open_loop.append(done / wall)
        closed_loop: list[float] = []
        for _ in range(repeats):
            scene.reset()
            t0 = time.perf_counter()
            n = len(scripted_reach(scene, flt, _all_waypoints(scene)).t)
            closed_loop.append(n / (time.perf_counter() - t0))
    best, best_closed = max(open_loop), max(closed_loop)
    return {
        "steps": steps,
        "steps_per_s": round(best, 1),
        "realtime_factor": round(best * CONTROL_DT, 1),
        "control_hz": round(1.0 / CONTROL_DT, 1),
        "physics_substeps": PHYSICS_SUBSTEPS,
        "closed_loop_steps_per_s": round(best_closed, 1),
        "closed_loop_realtime_factor": round(best_closed * CONTROL_DT, 1),
        "runs_realtime_factor": [round(r * CONTROL_DT, 1) for r in open_loop],
        "faults": flt.faults,
        "machine": machine(),
    }


def _recorded(n_per_task: int, seed: int, tasks: Sequence[str] = tuple(TASKS)) -> list[Interaction]:
    """Unassisted interactions of a simulated participant, ``n_per_task`` of each task."""
    rng = np.random.default_rng(seed)
    out = []
    with Scene() as scene:
        for name in tasks:
            for _ in range(n_per_task):
                result = run_trial(
                    scene,
                    get_task(name),
                    SimulatedParticipant(),
                    NoAssist(),
                    SafetyFilter(),
                    rng=rng,
                )
                out.append(result.interaction())
    return out


def bench_train(interactions: int = 30, seed: int = 0) -> dict[str, object]:
    """``sari bench train``: one training round of the learned assistant on recordings."""
    import torch

    torch.set_num_threads(1)
    data = _recorded(max(1, round(interactions / len(TASKS))), seed)
    model = SariAssistant()
    report = model.fit(data)
    return {
        "interactions": len(data),
        "steps": int(sum(len(d) for d in data)),
        "seconds": round(report.seconds, 2),
        "final_loss": round(report.metrics["decoder_loss"], 4),
        "auc": round(report.metrics.get("auc", float("nan")), 4),
        "torch_threads": torch.get_num_threads(),
        "machine": machine(),
    }


class _Timed(Assistant):
    """Measures the wall time of every ``act`` of the wrapped assistant."""

    def __init__(self, inner: Assistant) -> None:
        self.inner, self.name = inner, inner.name
        self.times: list[int] = []

    def reset(self) -> None:
        self.inner.reset()

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        t0 = time.perf_counter_ns()
        out = self.inner.act(q, a_h)
        self.times.append(time.perf_counter_ns() - t0)
        return out


def bench_step(trials: int = 6, seed: int = 0) -> dict[str, object]:
    """``sari bench step``: the assisted control step (participant, act, blend, filter, physics)."""
    import torch

    torch.set_num_threads(1)
    demos = _recorded(5, seed, tasks=("drawer",))
    model = SariAssistant()
    model.fit(demos)
    timed = _Timed(model)
    step_ns: list[int] = []
    last = [0]

    def tick(k: int, _: Scene) -> None:
        now = time.perf_counter_ns()
        if k > 0:
            step_ns.append(now - last[0])
        last[0] = now

    rng = np.random.default_rng(seed + 1)
    with Scene() as scene:
        for i in range(trials):
            task = get_task("drawer" if i % 2 == 0 else "soup_can")
            run_trial(
                scene, task, SimulatedParticipant(), timed, SafetyFilter(), rng=rng, observer=tick
            )
    steps = np.array(step_ns) / 1e3
    acts = np.array(timed.times) / 1e3
    return {
        "steps": len(steps),
        "step_p50_us": round(float(np.percentile(steps, 50)), 1),
        "step_p99_us": round(float(np.percentile(steps, 99)), 1),
        "act_p50_us": round(float(np.percentile(acts, 50)), 1),
        "act_p99_us": round(float(np.percentile(acts, 99)), 1),
        "control_hz": round(1.0 / CONTROL_DT, 1),
        "machine": machine(),
    }


def bench_study(
    participants: int = 4,
    seed: int = 1,
    protocol: str | os.PathLike[str] | None = None,
    backend: str = "process",
) -> dict[str, object]:
    """Wall time of the paper protocol with ``participants`` simulated people on 1 and 2 workers.

    Both runs go to temporary folders and must record the same trials (apart
    from the ``wall_*`` columns); the check is part of the result.
    """
    import tempfile
    from pathlib import Path

    import pandas as pd

    from study.runner import run

    path = (
        Path(protocol) if protocol else Path(__file__).resolve().parents[1] / "protocols/paper.yaml"
    )
    seconds: dict[int, float] = {}
    tables: dict[int, pd.DataFrame] = {}
    with tempfile.TemporaryDirectory(prefix="sari-bench-") as tmp:
        for workers in (1, 2):
            t0 = time.perf_counter()
            folder = run(
                path,
                Path(tmp) / f"w{workers}",
                participants,
                workers,
                seed,
                backend=backend,
                progress=False,
            )
            seconds[workers] = time.perf_counter() - t0
            trials = pd.read_parquet(folder / "trials.parquet")
            tables[workers] = trials.drop(
                columns=[c for c in trials.columns if str(c).startswith("wall_")]
            )
    same = tables[1].equals(tables[2])
    return {
        "participants": participants,
        "trials": int(len(tables[1])),
        "backend": backend,
        "seconds_1": round(seconds[1], 1),
        "seconds_2": round(seconds[2], 1),
        "speedup": round(seconds[1] / seconds[2], 2),
        "same_trials": same,
        **machine(),
    }
