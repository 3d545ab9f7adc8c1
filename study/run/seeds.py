"""Every random stream of a session, from the run seed and where it is used (no global RNG).

Seeds are built with ``np.random.SeedSequence`` from the run seed, the
participant's index and the place in the session: the phase index and trial
number (plus the attempt of a redo) for a trial, a tag and the round for a
model fit, a tag for the participant's own settings and for the synthetic
survey. The tags are far above any phase index, so no two uses share a stream.
"""

from __future__ import annotations

import numpy as np

SURVEY_TAG = 1_000_001
"""Entropy tag of the synthetic survey answers."""
MODEL_TAG = 1_000_002
"""Entropy tag of a model fit (followed by the round)."""
PARTICIPANT_TAG = 1_000_003
"""Entropy tag of a simulated participant's settings."""


def seed_of(*entropy: int) -> int:
    """A 63-bit seed from ``entropy`` (non-negative ints)."""
    state = np.random.SeedSequence(list(entropy)).generate_state(2, dtype=np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1])) & ((1 << 63) - 1)


def rng_of(*entropy: int) -> np.random.Generator:
    """A generator seeded from ``entropy`` (non-negative ints)."""
    return np.random.default_rng(np.random.SeedSequence(list(entropy)))


def trial_id(phase: str, k: int, attempt: int) -> str:
    """The id of trial ``k`` of ``phase``: ``<phase>-<k>``, a redo ``<phase>-<k>-r<attempt>``."""
    base = f"{phase}-{k:03d}"
    return base if attempt == 0 else f"{base}-r{attempt}"
