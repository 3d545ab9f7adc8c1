"""``sari bench sim``: control steps per second of the physics and the safety filter."""

from __future__ import annotations

import time

import numpy as np

from robot.panda import CONTROL_DT, PHYSICS_SUBSTEPS
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.bench.machine import machine
from study.bench.recorded_states import all_waypoints
from study.experiments.reach import scripted_reach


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
        commands = scripted_reach(scene, flt, all_waypoints(scene)).command
        open_loop: list[float] = []
        for _ in range(repeats):
            done, wall = 0, 0.0
            while done < steps:
                scene.reset()
                panda, a_prev = scene.panda, np.zeros(7)
                t0 = time.perf_counter()
                for cmd in commands:
                    result = flt(panda.filter_state(a_prev), cmd)
                    panda.apply(result.safe)
                    a_prev = result.command
                wall += time.perf_counter() - t0
                done += len(commands)
            open_loop.append(done / wall)
        closed_loop: list[float] = []
        for _ in range(repeats):
            scene.reset()
            t0 = time.perf_counter()
            n = len(scripted_reach(scene, flt, all_waypoints(scene)).t)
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
