"""Goodness of fit: the recorded No Assist trials next to the fitted participant's own.

Each recorded No Assist trial is run again in the run's scene by the fitted
simulated participant (seeded generators, one per trial), and per task the
recorded and simulated means are put side by side: completion time, input
time (steps with the hand on the joystick), the share of steps with the hand
off, the path length, and the path shape (mean distance between the recorded
and the simulated hand paths, each resampled at 50 points of equal arc length;
for comparison, the same between two recorded trials of the task).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from study.calibrate.streams import TrialStream
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.trial.teleop import InterfaceConfig


def _resample(path: np.ndarray, n: int = 50) -> np.ndarray:
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return np.repeat(path[:1], n, axis=0)
    at = np.linspace(0.0, s[-1], n)
    return np.column_stack([np.interp(at, s, path[:, i]) for i in range(3)])


def _shape_gap(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.linalg.norm(_resample(a) - _resample(b), axis=1)))


def _summary(dt: float, active: np.ndarray, path: np.ndarray) -> dict[str, float]:
    return {
        "duration_s": dt * len(active),
        "input_time_s": dt * float(np.sum(active)),
        "hand_off_share": float(1.0 - np.mean(active)) if len(active) else 0.0,
        "path_length_m": float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1))),
    }


def goodness_of_fit(
    streams: Sequence[TrialStream],
    config: SimulatedConfig,
    interface: InterfaceConfig,
    protocol: dict[str, Any],
    *,
    seed: int = 0,
) -> dict[str, dict[str, Any]]:
    """Recorded vs. simulated No Assist trials, per task.

    Args:
        streams: The participant's trials (only the No Assist ones are used).
        config: The fitted participant.
        interface: The run's interface.
        protocol: The run's resolved protocol (its scene).
        seed: Seed of the simulated trials' generators.

    Returns:
        Per task: ``recorded`` and ``simulated`` means of each measure,
        ``shape_gap_m`` (recorded vs. simulated paths) and ``shape_gap_between_m``
        (between recorded trials; NaN with one trial).
    """
    from assist.base import NoAssist
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.protocol import parse_protocol
    from study.trial.loop import run_trial
    from study.trial.tasks import get_task

    trials = [s for s in streams if s.noassist]
    out: dict[str, dict[str, Any]] = {}
    scene_cfg = parse_protocol(protocol, "meta.json").scene_config()
    with Scene(scene_cfg) as scene:
        sims: dict[str, list[tuple[dict[str, float], np.ndarray]]] = {}
        recs: dict[str, list[tuple[dict[str, float], np.ndarray]]] = {}
        for i, s in enumerate(trials):
            person = SimulatedParticipant(config, interface)
            result = run_trial(
                scene,
                get_task(s.task),
                person,
                NoAssist(),
                SafetyFilter(),
                rng=np.random.default_rng([seed, i]),
                interface=interface,
            )
            steps = result.steps
            sim_active = np.any(steps["u_h"] != 0.0, axis=1)
            sims.setdefault(s.task, []).append(
                (_summary(s.dt, sim_active, steps["ee"]), np.asarray(steps["ee"]))
            )
            recs.setdefault(s.task, []).append((_summary(s.dt, s.active, s.ee), s.ee))
    for task, rec in recs.items():
        sim = sims[task]
        keys = rec[0][0].keys()
        gaps = [_shape_gap(r[1], m[1]) for r, m in zip(rec, sim, strict=True)]
        between = [
            _shape_gap(rec[i][1], rec[j][1])
            for i in range(len(rec))
            for j in range(i + 1, len(rec))
        ]
        out[task] = {
            "trials": len(rec),
            "recorded": {k: float(np.mean([r[0][k] for r in rec])) for k in keys},
            "simulated": {k: float(np.mean([m[0][k] for m in sim])) for k in keys},
            "shape_gap_m": float(np.mean(gaps)),
            "shape_gap_between_m": float(np.mean(between)) if between else float("nan"),
        }
    return out
