"""The authors' Bayes baseline: policy blending over known goals, as their code ran it.

With ``s`` the hand's position at the trial's first step, ``x`` the current one
and a uniform prior, the belief in goal ``g_i`` is (recomputed every step, not
accumulated)::

    b_i ∝ exp(-beta (|x - s| + |x - g_i|)) / exp(-beta |s - g_i|)

The robot heads for the likeliest goal at ``clip(g* - x, -speed, speed)`` per
axis [m/s], and the blend weight is ``min(max_i b_i, cap)``; the first
``start_delay`` seconds are the human's alone. Only the hand's position is
evidence, never the person's command.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from assist.authors.config import AuthorsBayesConfig
from assist.base import Assistant
from assist.errors import AssistError
from assist.kinematics import Kinematics


def belief(x: np.ndarray, start: np.ndarray, goals: np.ndarray, rationality: float) -> np.ndarray:
    """The belief (G,) over ``goals`` (G, 3) [m] at hand position ``x`` from ``start`` [m]."""
    detour = np.linalg.norm(x - start) + np.linalg.norm(goals - x, axis=1)
    direct = np.linalg.norm(goals - start, axis=1)
    log_b = -rationality * (detour - direct)
    b = np.exp(log_b - log_b.max())
    return np.asarray(b / b.sum())


class AuthorsBayes(Assistant):
    """Policy blending with the authors' belief, cap and action.

    Args:
        goals: Goal positions (G, 3) [m], in the frame of ``kinematics``.
        names: The goals' task names.
        config: Belief, cap, speed and start delay.
        kinematics: The arm's hand position and Cartesian-to-joint mapping.
        dt: Control period [s] (for the start delay).
    """

    name = "authors_bayes"

    def __init__(
        self,
        goals: np.ndarray,
        names: Sequence[str],
        config: AuthorsBayesConfig,
        kinematics: Kinematics,
        dt: float,
    ) -> None:
        self.goals = np.asarray(goals, dtype=float)
        if self.goals.ndim != 2 or self.goals.shape[1] != 3 or len(self.goals) == 0:
            raise AssistError(f"AuthorsBayes: goals must be (G, 3), got {self.goals.shape}")
        if len(names) != len(self.goals):
            raise AssistError("AuthorsBayes: one name per goal")
        if not dt > 0:
            raise AssistError(f"AuthorsBayes: dt must be > 0, got {dt}")
        self.names = list(names)
        self.config = config
        self.kinematics = kinematics
        self.delay = round(config.start_delay / dt)
        self.reset()

    def reset(self) -> None:
        """A new trial: the next step's hand position is its start."""
        self.start: np.ndarray | None = None
        self.steps = 0
        self.b = np.full(len(self.goals), 1.0 / len(self.goals))

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """The straight-line proposal to the likeliest goal and the capped belief."""
        x = np.asarray(self.kinematics.position(q), dtype=float)
        if self.start is None:
            self.start = x.copy()
        cfg = self.config
        self.b = belief(x, self.start, self.goals, cfg.rationality)
        best = int(np.argmax(self.b))
        v = np.clip(self.goals[best] - x, -cfg.speed, cfg.speed)
        a_r = np.asarray(self.kinematics.to_joint(q, v), dtype=float)
        weight = min(float(self.b[best]), cfg.cap)
        beta = weight if self.steps >= self.delay else 0.0
        self.steps += 1
        return a_r, beta
