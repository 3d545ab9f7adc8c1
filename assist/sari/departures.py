"""Departure negatives: the person, at a seen state, pushing away from what the robot would do.

The deformations of :mod:`assist.deform` bend whole recorded paths; the case
that matters on a new task is narrower. The person starts like a seen task,
the robot replicates it, and the person pushes elsewhere from a state the
discriminator knows well. :func:`departure_inputs` makes that case from the
recorded steps: each keeps its history and state, and its human action is
replaced by one whose cosine to the decoder's proposal there is at most
``bound``, either

- ``"other"``: the action another recorded interaction took at the nearest
  state (another task's input under this task's latent; the person's own
  command space, so nothing but the disagreement tells it apart), or
- ``"random"``: a direction drawn at the wanted cosine to the proposal, at the
  recorded speed.

An ``"other"`` step with no candidate below the bound falls back to ``"random"``.
"""

from __future__ import annotations

import numpy as np
import torch

from assist.errors import AssistError
from assist.networks import MLP, Encoder
from assist.steps import Steps

MODES = ("other", "random")
"""Where a departure's action comes from (see the module docstring)."""

NEIGHBOURS = 12
"""Nearest states of other interactions an ``"other"`` departure picks its action from."""


def at_cosine(proposal: np.ndarray, bound: float, rng: np.random.Generator) -> np.ndarray:
    """Unit directions whose cosine to each row of ``proposal`` is uniform in ``[-1, bound]``.

    Args:
        proposal: (N, D) directions, any nonzero length.
        bound: Largest cosine, in (-1, 1].
        rng: Draws the cosines and the orthogonal parts.

    Returns:
        (N, D) unit rows.
    """
    p = proposal / np.maximum(np.linalg.norm(proposal, axis=1, keepdims=True), 1e-12)
    g = rng.standard_normal(p.shape)
    g -= np.sum(g * p, axis=1, keepdims=True) * p
    g /= np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-12)
    c = rng.uniform(-1.0, bound, size=(len(p), 1))
    return c * p + np.sqrt(1.0 - c**2) * g


def _cosine(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    size = np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1)
    return np.sum(a * b, axis=-1) / np.maximum(size, 1e-12)


def departure_actions(
    data: Steps,
    rows: np.ndarray,
    proposal: np.ndarray,
    bound: float,
    mode: str,
    rng: np.random.Generator,
) -> np.ndarray:
    """Normalized human actions departing from ``proposal`` at the steps ``rows`` of ``data``.

    Args:
        data: The recorded steps (normalized).
        rows: (N,) step indices the departures are made at.
        proposal: (N, 7) the decoder's normalized action at those steps.
        bound: Largest cosine of a departure to its proposal.
        mode: One of :data:`MODES`.
        rng: Every random draw.

    Returns:
        (N, 7) actions; each row's cosine to its proposal is at most ``bound``.

    Raises:
        AssistError: For an unknown mode or a bound outside (-1, 1].
    """
    if mode not in MODES:
        raise AssistError(f"departures: unknown mode {mode!r} (choices: {', '.join(MODES)})")
    if not -1.0 < bound <= 1.0:
        raise AssistError(f"departures: bound must be in (-1, 1], got {bound}")
    speed = np.linalg.norm(data.a[rows], axis=1, keepdims=True)
    speed = speed * rng.uniform(0.7, 1.5, size=speed.shape)
    out = speed * at_cosine(proposal, bound, rng)
    if mode == "random":
        return out
    pool = np.flatnonzero(data.active)
    for i, row in enumerate(rows):
        others = pool[data.start[pool] != data.start[row]]
        if len(others) == 0:
            continue
        dist = np.sum((data.q[others] - data.q[row]) ** 2, axis=1)
        near = others[np.argsort(dist, kind="stable")[:NEIGHBOURS]]
        ok = near[_cosine(data.a[near], proposal[i]) <= bound]
        if len(ok):
            out[i] = data.a[ok[int(rng.integers(len(ok)))]]
    return out


def departure_inputs(
    encoder: Encoder,
    decoder: MLP,
    data: Steps,
    count: int,
    bound: float,
    mode: str,
    rng: np.random.Generator,
    residual: bool = True,
) -> torch.Tensor:
    """Discriminator inputs (as :func:`assist.sari.training.discriminator_inputs`) of departures.

    Args:
        encoder: The trained encoder (its latent mean is used).
        decoder: The trained decoder.
        data: The recorded steps the departures are made at (active steps only).
        count: Number of departures, drawn uniformly over the active steps.
        bound: Largest cosine of a departure to the proposal.
        mode: One of :data:`MODES`.
        rng: Every random draw.
        residual: Include the gap to the proposal (False: zeros, as
            ``SariConfig.disc_residual`` False does for every input).

    Returns:
        (count, F + 21) inputs.
    """
    active = np.flatnonzero(data.active)
    if count <= 0 or len(active) == 0:
        return torch.zeros((0, data.features.shape[1] + 21))
    rows = active[rng.integers(len(active), size=count)]
    feats = torch.as_tensor(data.features[rows], dtype=torch.float32)
    q = torch.as_tensor(data.q[rows], dtype=torch.float32)
    with torch.no_grad():
        mean, _ = encoder(feats)
        predicted = decoder(torch.cat([q, mean], dim=1))
    proposal = predicted.numpy().astype(np.float64)
    a = departure_actions(data, rows, proposal, bound, mode, rng)
    a_t = torch.as_tensor(a, dtype=torch.float32)
    gap = a_t - predicted if residual else torch.zeros_like(a_t)
    return torch.cat([feats, q, a_t, gap], dim=1)
