"""Training samples of the authors' recipe, from recorded interactions.

Their demonstrations were logged every ``log_period``; a recorded interaction is
sampled at that period first (:func:`logged`). Each logged state then gives
(:func:`policy_samples`) ``label_copies`` samples of input ``(start, current)``
with label ``q[k + lookahead] - (q[k] + noise)``, the displacement to the state
``lookahead`` logged steps ahead from a noisy copy of the current one; the
labels are states' displacements, not the person's commands. The discriminator
(:func:`discriminator_samples`) sees every logged state as seen behaviour, and
as unseen behaviour each interaction cut into ``halves`` pieces, each bent
``deformations`` times in a row by one impulse drawn per piece.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from assist.authors.config import AuthorsConfig
from assist.authors.geometry import deform, hand_position
from assist.data import Interaction
from assist.errors import AssistError


def logged(interaction: Interaction, period: float) -> np.ndarray:
    """Joint positions (K, 7) [rad] of ``interaction`` every ``period`` [s], the first kept."""
    stride = max(1, round(period / interaction.dt))
    return np.asarray(interaction.q[::stride])


def encoder_input(start: np.ndarray, q: np.ndarray, choice: str) -> np.ndarray:
    """The encoder's (or a state policy's) input rows for start ``(7,)`` and states ``(N, 7)``."""
    q = np.atleast_2d(q)
    if choice == "current":
        return np.array(q, dtype=float)
    return np.hstack([np.broadcast_to(start, q.shape), q])


def discriminator_input(start: np.ndarray, q: np.ndarray, choice: str) -> np.ndarray:
    """The discriminator's input rows for start ``(7,)`` and states ``(N, 7)``."""
    q = np.atleast_2d(q)
    if choice == "start_current_joint":
        return np.hstack([np.broadcast_to(start, q.shape), q])
    x0 = hand_position(start)
    return np.hstack([np.broadcast_to(x0, (len(q), 3)), hand_position(q)])


def policy_samples(
    interactions: Sequence[Interaction], cfg: AuthorsConfig, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inputs of the encoder, states and labels of every logged state's noisy copies.

    Returns:
        ``(inputs (M, 14 or 7), states (M, 7), labels (M, 7))``.

    Raises:
        AssistError: If no interaction is longer than the lookahead.
    """
    inputs, states, labels = [], [], []
    for inter in interactions:
        q = logged(inter, cfg.log_period)
        n = len(q) - cfg.lookahead
        if n <= 0:
            continue
        now = np.repeat(q[:n], cfg.label_copies, axis=0)
        ahead = np.repeat(q[cfg.lookahead :], cfg.label_copies, axis=0)
        noise = rng.normal(0.0, cfg.label_noise, size=now.shape)
        labels.append(ahead - (now + noise))
        states.append(now)
        inputs.append(encoder_input(q[0], now, cfg.encoder_input))
    if not labels:
        raise AssistError(
            f"authors' recipe: no interaction is longer than {cfg.lookahead} logged steps"
        )
    return np.vstack(inputs), np.vstack(states), np.vstack(labels)


def discriminator_samples(
    interactions: Sequence[Interaction], cfg: AuthorsConfig, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Inputs and classes (0: seen, 1: deformed) of the discriminator's samples."""
    rows, classes = [], []
    for inter in interactions:
        q = logged(inter, cfg.log_period)
        start = q[0]
        rows.append(discriminator_input(start, q, cfg.discriminator_input))
        classes.append(np.zeros(len(q), dtype=np.int64))
        for piece in np.array_split(q, min(cfg.halves, len(q))):
            tau = rng.uniform(-cfg.impulse, cfg.impulse, size=7)
            bent = piece
            for _ in range(cfg.deformations):
                bent = deform(bent, tau)
                rows.append(discriminator_input(start, bent, cfg.discriminator_input))
                classes.append(np.ones(len(bent), dtype=np.int64))
    return np.vstack(rows), np.concatenate(classes)
