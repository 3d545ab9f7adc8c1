"""Safety-filter inputs recorded in the physics scene, and ``sari bench safety`` on them."""

from __future__ import annotations

import numpy as np

from robot.command import SafeCommand
from robot.safety import FilterState, SafetyFilter
from robot.scene import Scene
from study.bench.machine import machine
from study.bench.safety import bench_safety
from study.experiments.reach import Waypoint, demo_waypoints, scripted_reach


def all_waypoints(scene: Scene) -> list[Waypoint]:
    """Every task target, then the demo reach (into the table, the drawer)."""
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
            log = scripted_reach(scene, flt, all_waypoints(scene))
            # Replay the log to rebuild each step's filter state.
            scene.reset()
            a_prev = np.zeros(7)
            for cmd, safe in zip(log.command, log.safe, strict=True):
                state = scene.panda.filter_state(a_prev)
                scale = rng.choice([1.0, 1.0, 2.0, 4.0])
                out.append((state, cmd * scale + rng.normal(0.0, 0.05, 7)))
                # a replay of the filtered log: its commands already passed the filter
                scene.panda.apply(SafeCommand.unfiltered(scene.panda, safe))
                a_prev = safe
                if len(out) >= n:
                    break
    return out


def bench_safety_recorded(n: int = 10_000, seed: int = 0) -> dict[str, object]:
    """``sari bench safety``: the filter on states recorded in the physics scene."""
    result = bench_safety(n=n, seed=seed, states=recorded_states(n, seed))
    return {**result, "states": "recorded", "machine": machine()}
