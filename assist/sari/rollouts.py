"""Shared-control rollouts: the states the robot itself drags the arm into.

The recordings and their deformations only show states the *person* led the
arm through. Under shared control the robot pulls the arm towards what it
replicates, and on a new task that is somewhere no recording went: the person
pushing one way, the robot the other. :func:`shared_rollouts` replays
interactions under the trained encoder-decoder: a kinematic arm
(``q[k+1] = q[k] + dt * a``) moves with the blend ``beta * a_R + (1 - beta) *
a_H`` of paper Eq. 2, where ``a_R`` comes from the decoder on the rollout's own
history and ``a_H`` is a person tracking a target path: the recorded action
there plus a pull back to it (gain ``correction_gain``, as the corrective
labels of :mod:`assist.recipe`), at most the recorded top speed.

- Seen: a recorded interaction as the target; the robot mostly agrees, and the
  states are those an assisted repetition of a seen task visits.
- Unseen: a deformation of it (:func:`assist.deform.deformed_onset`) as the
  target, labelled from its onset on; the robot replicates the seen task and
  the person departs from it, as on a new task.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from assist.deform import DeformConfig, deformed_onset
from assist.history import History, Normalizer
from assist.networks import NumpyMLP
from assist.steps import Pair


def shared_rollout(
    target: Pair,
    encoder: NumpyMLP,
    decoder: NumpyMLP,
    norm: Normalizer,
    latent: int,
    beta: float,
    gain: float,
    dt: float,
) -> Pair:
    """One rollout of a person tracking ``target`` under shared control with the robot.

    Args:
        target: The path the person wants, ``(q, a_h)`` of shape (T, 7); idle rows
            of ``a_h`` stay idle (the person lets go there).
        encoder: The trained encoder (numpy twin); its latent mean is used.
        decoder: The trained decoder (numpy twin).
        norm: The assistant's normalizer.
        latent: Latent dimension.
        beta: The robot's share of control, in [0, 1].
        gain: Pull of the person back to the target path [1/s].
        dt: Control period [s].

    Returns:
        The rollout's ``(q, a_h)`` of shape (T, 7): the states visited and the
        person's commands there.
    """
    q_t, a_t = target
    active = np.any(a_t != 0.0, axis=1)
    top = float(np.max(np.linalg.norm(a_t[active], axis=1))) if active.any() else 0.0
    hist = History(norm)
    q = q_t[0].copy()
    qs, acts = np.empty_like(q_t), np.zeros_like(a_t)
    for k in range(len(q_t)):
        qs[k] = q
        z = encoder(hist.features)[:latent]
        a_r = decoder(np.concatenate([norm.q(q), z])) * norm.a_scale
        a_h = np.zeros(7)
        if active[k]:
            a_h = a_t[k] + gain * (q_t[k] - q)
            speed = float(np.linalg.norm(a_h))
            if speed > top > 0:
                a_h *= top / speed
        acts[k] = a_h
        hist.update(q, a_h)
        q = q + dt * (beta * a_r + (1.0 - beta) * a_h)
    return qs, acts


def shared_rollouts(
    pairs: Sequence[Pair],
    count: int,
    encoder: NumpyMLP,
    decoder: NumpyMLP,
    norm: Normalizer,
    latent: int,
    beta: float,
    gain: float,
    deform: DeformConfig,
    rng: np.random.Generator,
    dt: float,
) -> tuple[list[Pair], list[tuple[np.ndarray, np.ndarray, int]]]:
    """Seen and unseen rollouts (see the module docstring), ``count`` of each.

    Args:
        pairs: The recorded interactions.
        count: Rollouts of each kind.
        encoder: The trained encoder (numpy twin).
        decoder: The trained decoder (numpy twin).
        norm: The assistant's normalizer.
        latent: Latent dimension.
        beta: The robot's share of control in the rollouts.
        gain: The person's pull back to the target [1/s].
        deform: How the unseen targets are deformed.
        rng: Every random draw (the picks, then each deformation in turn).
        dt: Control period [s].

    Returns:
        The seen rollouts, and the unseen ones with their onsets.
    """
    seen: list[Pair] = []
    unseen: list[tuple[np.ndarray, np.ndarray, int]] = []
    if count <= 0 or not pairs:
        return seen, unseen
    picks = rng.integers(len(pairs), size=(count, 2))
    for i, j in picks:
        seen.append(shared_rollout(pairs[int(i)], encoder, decoder, norm, latent, beta, gain, dt))
        q_d, a_d, onset = deformed_onset(*pairs[int(j)], rng, deform, dt)
        q_r, a_r = shared_rollout((q_d, a_d), encoder, decoder, norm, latent, beta, gain, dt)
        unseen.append((q_r, a_r, onset))
    return seen, unseen
