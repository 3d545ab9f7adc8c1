"""The discriminator's training samples, made from recorded interactions.

:func:`discriminator_samples` makes the discriminator's
seen behaviour (the recordings, plus noisier copies) and unseen behaviour
(deformations of them, counted from where they leave the recording, or whole
with ``SariConfig.neg_home``).
"""

from __future__ import annotations

import numpy as np

from assist.deform import negatives_with_onset
from assist.history import Normalizer
from assist.sari.config import SariConfig
from assist.steps import Pair, Steps, stack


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
    # neg_home: the steps before the onset (the shared start) stay in, labelled unseen too
    onsets = None if cfg.neg_home else [onset for _, _, onset in made]
    neg = stack(norm, [(q, a) for q, a, _ in made], onsets)
    return stack(norm, positives), neg
