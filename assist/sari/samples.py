"""Training samples of the learned assistant, stacked from recorded interactions.

:func:`stack` turns interactions into one table of steps (history features,
normalized state and human action, whether the human was active, where each
interaction starts); :func:`discriminator_samples` makes the discriminator's
seen behaviour (the recordings, plus noisier copies) and unseen behaviour
(deformations of them, counted from where they leave the recording).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from assist.deform import negatives_with_onset
from assist.history import Normalizer, batch_features
from assist.sari.config import SariConfig

Pair = tuple[np.ndarray, np.ndarray]
"""One interaction's joint positions q (T, 7) [rad] and human actions a_H (T, 7) [rad/s]."""


@dataclass
class Steps:
    """Stacked training steps of several interactions.

    Attributes:
        features: (N, F) history features before each step.
        q: (N, 7) normalized joint positions.
        a: (N, 7) normalized human actions.
        active: (N,) whether the step is used (the human was active).
        start: (N,) index of the first row of the step's interaction.
    """

    features: np.ndarray
    q: np.ndarray
    a: np.ndarray
    active: np.ndarray
    start: np.ndarray


def stack(norm: Normalizer, pairs: Sequence[Pair], onsets: Sequence[int] | None = None) -> Steps:
    """Stack interactions; with ``onsets``, steps before each onset count as inactive."""
    feats, qs, acts, active, start = [], [], [], [], []
    offset = 0
    for i, (q, a_h) in enumerate(pairs):
        feats.append(batch_features(norm, q, a_h))
        qs.append(norm.q(q))
        acts.append(norm.a(a_h))
        mask = np.any(a_h != 0.0, axis=1)
        if onsets is not None:
            mask[: onsets[i]] = False
        active.append(mask)
        start.append(np.full(len(q), offset))
        offset += len(q)
    return Steps(*(np.concatenate(x) for x in (feats, qs, acts, active, start)))


def discriminator_samples(
    pairs: list[Pair],
    norm: Normalizer,
    cfg: SariConfig,
    rng: np.random.Generator,
    dt: float,
    augment: bool = True,
) -> tuple[Steps, Steps]:
    """Positives (recorded, plus noisier copies) and negatives (deformed, from their onset).

    Args:
        pairs: The recorded interactions.
        norm: The assistant's normalizer.
        cfg: Noise level and number of negatives.
        rng: Draws the noise and the deformations (in that order).
        dt: Control period of the interactions [s].
        augment: Add the noisier copies of the recordings to the positives.

    Returns:
        The positives and the negatives.
    """
    positives = list(pairs)
    if augment and cfg.positive_noise > 0:
        # A noisier repetition of a seen task is still the seen task.
        for q, a_h in pairs:
            active = np.any(a_h != 0.0, axis=1)
            noisy = a_h.copy()
            level = rng.uniform(0.0, cfg.positive_noise)
            noisy[active] += rng.normal(0.0, level, size=(int(active.sum()), 7))
            positives.append((q, noisy))
    made = negatives_with_onset(
        pairs, cfg.negatives_per_interaction * len(pairs), rng, cfg.deform, dt
    )
    neg = stack(norm, [(q, a) for q, a, _ in made], [onset for _, _, onset in made])
    return stack(norm, positives), neg
