"""A running summary of the human's side of an interaction, updated in O(1) per step.

The summary is a bank of exponential filters over the normalized pairs
``(q, a_H)``, at several time constants, plus a count of the human's input
steps. It is the recurrent part of the learned encoder (and the history input
of the imitation baselines): a fixed linear recurrence whose read-out is
learned. Only steps with human input advance it, so a participant who lets go
of the joystick leaves it exactly as it was: what was recognized is kept.

The same summary is computed for whole recorded interactions at once
(:func:`batch_features`) and step by step at run time (:class:`History`); the
two agree to float precision (tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

from assist.errors import AssistError

DECAYS = (0.8, 0.95, 0.99)
"""Per-input-step decay of each filter (time constants of 5, 20 and 100 input steps)."""

N_JOINTS = 7


@dataclass(frozen=True)
class Normalizer:
    """Affine scaling of joint positions and human actions, fitted on the training data.

    Attributes:
        q_mean: Mean joint position (7,) [rad].
        q_scale: Spread of joint positions (7,) [rad].
        a_scale: Typical magnitude of the human's joint velocities (7,) [rad/s].
    """

    q_mean: np.ndarray
    q_scale: np.ndarray
    a_scale: np.ndarray

    @classmethod
    def fit(cls, q: np.ndarray, a_h: np.ndarray) -> Normalizer:
        """Scales from stacked steps (active human steps for ``a_h``), with floors."""
        active = np.any(a_h != 0.0, axis=1)
        a = a_h[active] if active.any() else a_h
        return cls(
            q_mean=q.mean(axis=0),
            q_scale=np.maximum(q.std(axis=0), 0.05),
            a_scale=np.maximum(np.sqrt(np.mean(a**2, axis=0)), 0.02),
        )

    def q(self, q: np.ndarray) -> np.ndarray:
        """Normalized joint positions."""
        return (q - self.q_mean) / self.q_scale

    def a(self, a: np.ndarray) -> np.ndarray:
        """Normalized joint velocities."""
        return a / self.a_scale

    def to_dict(self) -> dict[str, list[float]]:
        """JSON-ready form."""
        return {k: getattr(self, k).tolist() for k in ("q_mean", "q_scale", "a_scale")}

    @classmethod
    def from_dict(cls, data: dict[str, list[float]]) -> Normalizer:
        """Inverse of :meth:`to_dict`."""
        try:
            arrays = {
                k: np.asarray(data[k], dtype=np.float64) for k in ("q_mean", "q_scale", "a_scale")
            }
        except (KeyError, TypeError, ValueError) as exc:
            raise AssistError(f"normalizer: malformed entry ({exc})") from None
        if any(v.shape != (N_JOINTS,) for v in arrays.values()):
            raise AssistError("normalizer: every entry must have 7 values")
        return cls(**arrays)


FEATURES = 2 * N_JOINTS * len(DECAYS) + 1
"""Width of the history summary."""


def _inputs(norm: Normalizer, q: np.ndarray, a_h: np.ndarray) -> np.ndarray:
    return np.concatenate([norm.q(q), norm.a(a_h)], axis=-1)


def batch_features(
    norm: Normalizer, q: np.ndarray, a_h: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """History summaries *before* each step of a recorded interaction.

    Row ``k`` summarizes the human's input steps ``0 .. k-1`` (row 0 is the empty
    history), i.e. what the assistant knows when it acts at step ``k``.

    Args:
        norm: Scaling of the inputs.
        q: Joint positions (T, 7) [rad].
        a_h: Human commands (T, 7) [rad/s]; all-zero rows are idle.
        out: Where to write the summaries, a float64 array (T, :data:`FEATURES`)
            (a new one if None; :func:`assist.steps.stack` writes into its table).

    Returns:
        Summaries (T, :data:`FEATURES`).

    Raises:
        AssistError: If ``out`` has the wrong shape or type.
    """
    if out is None:
        out = np.empty((len(q), FEATURES))
    elif out.shape != (len(q), FEATURES) or out.dtype != np.float64:
        raise AssistError(
            f"batch_features: out must be float64 of shape {(len(q), FEATURES)}, "
            f"got {out.dtype} {out.shape}"
        )
    active = np.any(a_h != 0.0, axis=1)
    n_active = int(np.count_nonzero(active))
    # Filter the sequence of input steps only, then hold each value over idle steps:
    # state_j = d * state_(j-1) + (1 - d) * x_j from a zero state, per decay d (the
    # same products and sums as the step-by-step recursion, so equal bit for bit; tested)
    after = np.empty((n_active, FEATURES))
    if n_active:
        xa = _inputs(norm, q[active], a_h[active])
        width = xa.shape[1]
        for m, d in enumerate(DECAYS):
            after[:, width * m : width * (m + 1)] = lfilter([1.0 - d], [1.0, -d], xa, axis=0)
        after[:, -1] = np.log1p(np.arange(1, n_active + 1)) / 5.0
    # the number of input steps strictly before k: none up to the first input step
    count_before = np.cumsum(active) - active
    first = int(np.argmax(active)) + 1 if n_active else len(q)
    out[:first] = 0.0
    np.take(after, count_before[first:] - 1, axis=0, out=out[first:])
    return out


_TAILS: list[float] = [0.0]
"""The count feature by input-step count, ``np.log1p(count) / 5.0`` (0 for none), as computed."""


def _tail(count: int) -> float:
    """The last feature after ``count`` input steps (each value computed once per process)."""
    tails = _TAILS
    while len(tails) <= count:
        tails.append(float(np.log1p(len(tails)) / 5.0))
    return tails[count]


class History:
    """The incremental form of :func:`batch_features` for one running interaction."""

    def __init__(self, norm: Normalizer) -> None:
        self.norm = norm
        self._decay = np.repeat(np.array(DECAYS), 2 * N_JOINTS)
        self._rate = 1.0 - self._decay
        self.reset()

    def reset(self) -> None:
        """Start an empty history."""
        self._state = np.zeros(2 * N_JOINTS * len(DECAYS))
        self.count = 0
        self._features: np.ndarray | None = None

    @property
    def features(self) -> np.ndarray:
        """The summary of every input step seen so far (:data:`FEATURES`,), read-only.

        Kept until the next input step changes it (idle steps leave it as it is).
        """
        if self._features is None:
            features = np.append(self._state, _tail(self.count))
            features.setflags(write=False)
            self._features = features
        return self._features

    def update(self, q: np.ndarray, a_h: np.ndarray) -> bool:
        """Add one step; idle steps (``a_h`` all zero) leave the summary unchanged.

        Returns:
            Whether the step carried human input.
        """
        if not np.any(a_h != 0.0):
            return False
        self.update_normalized(self.norm.q(q), self.norm.a(a_h))
        return True

    def update_normalized(self, qn: np.ndarray, an: np.ndarray) -> None:
        """Add one input step given as ``norm.q(q)`` and ``norm.a(a_h)`` (not checked for idle)."""
        x = np.concatenate((qn, an) * len(DECAYS))  # np.tile of the two, in one copy
        # the summary is written in place of a new feature vector: decay * state, then
        # += rate * x (the products and the sum of ``decay * state + rate * x``, bit for bit)
        features = np.empty(FEATURES)
        state = features[:-1]
        np.multiply(self._decay, self._state, out=state)
        state += self._rate * x
        self.count += 1
        features[-1] = _tail(self.count)
        features.setflags(write=False)
        self._state, self._features = state, features
