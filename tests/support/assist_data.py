"""Synthetic interactions for the assist tests: no simulator, just joint-space reaches."""

from __future__ import annotations

from typing import Any

import numpy as np

from assist.data import Interaction

HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
GOALS = {
    "left": HOME + np.array([0.6, 0.3, 0.0, 0.4, 0.0, -0.3, 0.0]),
    "right": HOME + np.array([-0.6, 0.3, 0.0, 0.4, 0.0, -0.3, 0.0]),
    "far": HOME + np.array([0.0, 0.6, 0.0, 0.8, 0.0, 0.2, 0.0]),
}


def reach(
    goal: str, rng: np.random.Generator, dt: float = 0.02, idle_every: int = 40
) -> Interaction:
    """A noisy proportional reach to a goal with idle gaps (the human letting go now and then)."""
    target = GOALS[goal]
    q = HOME + rng.normal(0.0, 0.02, 7)
    qs, acts = [], []
    for k in range(400):
        err = target - q
        if np.linalg.norm(err) < 0.02:
            break
        a = err * min(1.0, 0.5 / np.linalg.norm(err)) * 2.0
        a = a + rng.normal(0.0, 0.03, 7)
        if k % idle_every >= idle_every - 5:
            a = np.zeros(7)  # a short idle gap
        qs.append(q.copy())
        acts.append(a)
        q = q + dt * a
    return Interaction(np.array(qs), np.array(acts), task=goal, dt=dt)


def dataset(per_goal: int, seed: int = 0) -> list[Interaction]:
    """``per_goal`` reaches to each goal."""
    rng = np.random.default_rng(seed)
    return [reach(g, rng) for g in GOALS for _ in range(per_goal)]


def replayed(model: Any, inter: Interaction, n: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """The actions and betas ``model`` gives on the first ``n`` recorded steps of ``inter``."""
    model.reset()
    acts, betas = [], []
    for q, a in list(zip(inter.q, inter.a_h, strict=True))[:n]:
        act, beta = model.act(np.asarray(q), np.asarray(a))
        acts.append(act)
        betas.append(beta)
    return np.array(acts), np.array(betas)
