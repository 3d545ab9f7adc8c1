"""The discriminator's positions-only input: where the hand started and where it is.

With ``SariConfig.disc_input = "positions"`` the discriminator reads 6 numbers,
the hand's position at the interaction's first step and at the current step
(the authors' choice: start + current end-effector xyz), computed from joint
positions by :func:`assist.authors.geometry.hand_position`. They are given in
units of :data:`SCALE` from the hand's position at the normalizer's mean pose,
so the network sees numbers of order one (the authors fed metres; centring and
scaling is a fixed affine map, chosen so a fixed number of gradient steps can
separate paths a few centimetres apart).
"""

from __future__ import annotations

import numpy as np
import torch

from assist.authors.geometry import hand_position
from assist.history import Normalizer
from assist.steps import Steps

SCALE = 0.05
"""Unit of the positions the discriminator reads [m]."""

WIDTH = 6
"""Inputs: start xyz, current xyz."""


def centre(norm: Normalizer) -> np.ndarray:
    """The origin of the inputs: the hand at the normalizer's mean joint position [m]."""
    return hand_position(norm.q_mean)


def scaled(hand: np.ndarray, norm: Normalizer) -> np.ndarray:
    """Hand positions (..., 3) [m] in the discriminator's units."""
    return (hand - centre(norm)) / SCALE


def position_features(q_start: np.ndarray, q: np.ndarray, norm: Normalizer) -> np.ndarray:
    """The input rows (N, 6) of start poses (N, 7) and current poses (N, 7) [rad]."""
    return np.concatenate(
        [scaled(hand_position(q_start), norm), scaled(hand_position(q), norm)], axis=-1
    )


def position_inputs(data: Steps, norm: Normalizer) -> torch.Tensor:
    """The discriminator's positions-only inputs of the active steps of ``data``.

    ``data`` holds normalized joint positions; the raw ones are recovered by the
    normalizer's inverse, and each step's start is its interaction's first row.
    """
    q = data.q * norm.q_scale + norm.q_mean
    rows = data.active
    start = q[data.start[rows]]
    return torch.as_tensor(position_features(start, q[rows], norm), dtype=torch.float32)
