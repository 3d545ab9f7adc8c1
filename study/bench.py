"""Benchmarks behind ``sari bench``: each returns a JSON-ready dict."""

from __future__ import annotations

import os
import platform
import time

import numpy as np

from robot.panda import CONTROL_DT, PHYSICS_SUBSTEPS
from robot.safety import FilterState, SafetyFilter
from robot.scene import Scene
from study.bench_safety import bench_safety
from study.reach import Waypoint, demo_waypoints, scripted_reach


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
