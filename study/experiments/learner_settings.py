"""The learners' training settings in the paper's simulations, per seed (quick: smoke runs)."""

from __future__ import annotations

import dataclasses

from assist.authors import AuthorsConfig
from assist.dagger import DaggerConfig
from assist.sari import SariConfig


def configs(seed: int, quick: bool) -> tuple[SariConfig, DaggerConfig]:
    """Training settings of the learners for one seed (``quick``: fewer steps, for smoke runs).

    DAgger and Dropout share the learned assistant's recipe (steps included), so a
    quick run shortens all of them alike.
    """
    sari, dagger = SariConfig(seed=seed), DaggerConfig(seed=seed)
    if quick:
        sari = dataclasses.replace(sari, steps=900, disc_steps=500, warm_steps=150)
        dagger = dataclasses.replace(dagger, steps=900)
    return sari, dagger


QUICK_EPOCHS = 50
"""Epochs of each of the authors' networks in a quick (smoke) run; theirs are 500."""


def authors_config(seed: int, quick: bool) -> AuthorsConfig:
    """The authors' recipe for one seed (``quick``: :data:`QUICK_EPOCHS`, for smoke runs only)."""
    theirs = AuthorsConfig(seed=seed)
    return dataclasses.replace(theirs, epochs=QUICK_EPOCHS) if quick else theirs
