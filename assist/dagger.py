"""Imitation baseline without a latent: DAgger (Ross et al. 2011).

:class:`DAgger` clones the human on all the data aggregated so far with the
learned assistant's own recipe (:mod:`assist.recipe`: the same steps, batch,
corrective labels and annealed learning rate); the only difference is what
the policy sees, the state alone instead of the state and a latent of the
history. It blends its action with a fixed ``beta`` once the human-only start
is over. Named options reach the earlier variants: ``history`` (the state and
the raw history summary, the paper's pi_R(s, tau)), ``dropout``, a constant
rate (``lr_final = 1``) and no corrective labels (``state_noise = 0``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from assist.base import Assistant, FitReport
from assist.data import Interaction
from assist.errors import AssistError
from assist.history import FEATURES, History, Normalizer
from assist.networks import MLP, NumpyMLP, save_checkpoint, set_seed_locally
from assist.recipe import Recipe, fit_policy
from assist.steps import stack

FORMAT_VERSION = 2
"""Version of the checkpoint metadata (2: the shared recipe, state-only input)."""


@dataclass(frozen=True)
class DaggerConfig:
    """Settings of the cloned policy (the recipe fields default to the learned assistant's).

    ``hidden``, ``history`` and ``dropout`` are what ``sari tune dagger`` chose (8
    configurations on tuning seeds 0-2, E1's final distance with 3 demonstrations;
    log: ``study/experiments/tuned/tune_dagger.json``).

    Attributes:
        hidden: Width of the hidden layers.
        steps: Gradient steps per training round.
        batch: Minibatch size [samples].
        lr: Adam learning rate.
        lr_final: Share of ``lr`` the cosine schedule reaches at the last step (1: constant).
        state_noise: Std of the training-state perturbation for corrective labels
            (normalized units); 0: plain behaviour cloning.
        correction_gain: Gain [1/s] of the corrective labels.
        history: Also feed the history summary (the paper's pi_R(s, tau)); False: the
            state only, so that the latent is the one difference to the learned assistant.
        dropout: Dropout probability on the hidden layers in training.
        beta: Share of control after the warm-up.
        warmup: Human input steps before the robot takes control.
        seed: Seed of the training.
        trainer: How a gradient step is computed (``autograd``, the paper's, or
            ``lean``: :mod:`assist.lean`, the same step to float rounding, faster).
    """

    hidden: int = 64
    steps: int = 2500
    batch: int = 128
    lr: float = 3e-3
    lr_final: float = 0.05
    state_noise: float = 0.15
    correction_gain: float = 2.0
    history: bool = False
    dropout: float = 0.0
    beta: float = 0.9
    warmup: int = 10
    seed: int = 0
    trainer: str = "autograd"

    def __post_init__(self) -> None:
        """Validate the ranges."""
        checks = {
            "hidden": self.hidden > 0,
            "steps": self.steps > 0,
            "batch": self.batch > 1,
            "lr": self.lr > 0,
            "lr_final": 0 < self.lr_final <= 1,
            "state_noise": self.state_noise >= 0,
            "dropout": 0 <= self.dropout < 1,
            "beta": 0 <= self.beta <= 1,
            "warmup": self.warmup >= 0,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise AssistError(f"DaggerConfig: out of range: {', '.join(bad)} ({self})")


class DAgger(Assistant):
    """Behaviour cloning from the state (optionally and the history) to the action."""

    name = "dagger"

    def __init__(self, config: DaggerConfig | None = None) -> None:
        self.config = config or DaggerConfig()
        self._build()
        self.norm: Normalizer | None = None
        self._fast: NumpyMLP | None = None
        self._history: History | None = None
        self.inputs = 0

    def _build(self) -> None:
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.config.seed)
            h = self.config.hidden
            n_in = 7 + (FEATURES if self.config.history else 0)
            self.policy = MLP([n_in, h, h, 7], dropout=self.config.dropout)

    @property
    def trained(self) -> bool:
        """Whether :meth:`fit` has run."""
        return self._fast is not None

    def reset(self) -> None:
        """A new interaction."""
        self.inputs = 0
        if self.norm is not None:
            self._history = History(self.norm)

    def _inputs(self, q: np.ndarray) -> np.ndarray:
        if self.norm is None or self._history is None:
            raise AssistError(f"{self.name}: not trained")
        if not self.config.history:
            return self.norm.q(q)
        return np.concatenate([self.norm.q(q), self._history.features])

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """The cloned action, blended at ``beta`` after the warm-up."""
        if self._fast is None or self.norm is None or self._history is None:
            return np.zeros(7), 0.0
        a_r = self._fast(self._inputs(q)) * self.norm.a_scale
        beta = self.config.beta if self.inputs >= self.config.warmup else 0.0
        if self._history.update(q, a_h):
            self.inputs += 1
        return a_r, beta

    # ------------------------------------------------------------------ training
    def fit(
        self, interactions: Sequence[Interaction], warm_start: bool = False, progress: bool = False
    ) -> FitReport:
        """Clone the human's actions from all ``interactions`` (aggregated data)."""
        if not interactions:
            raise AssistError("fit: no interactions to learn from")
        t0 = time.perf_counter()
        cfg = self.config
        if not (warm_start and self.trained):
            self._build()
            self.norm = Normalizer.fit(
                np.concatenate([np.asarray(i.q) for i in interactions]),
                np.concatenate([np.asarray(i.a_h) for i in interactions]),
            )
        norm = self.norm
        if norm is None:  # pragma: no cover
            raise AssistError("fit: no normalizer")
        pairs = [(np.asarray(i.q), np.asarray(i.a_h)) for i in interactions]
        data = stack(norm, pairs)
        with torch.random.fork_rng(devices=[]):
            gen = set_seed_locally(cfg.seed + len(interactions))
            losses = fit_policy(
                None, self.policy, norm, data, Recipe.of(cfg), cfg.steps, gen, progress, cfg.history
            )
        self.policy.eval()
        self._fast = NumpyMLP(self.policy)
        self.reset()
        return FitReport(len(interactions), time.perf_counter() - t0, tuple(losses), {})

    # ------------------------------------------------------------------ checkpoints
    def metadata(self) -> dict[str, Any]:
        """Sizes and normalizer (no weights)."""
        return {
            "kind": self.name,
            "format": FORMAT_VERSION,
            "config": asdict(self.config),
            "normalizer": self.norm.to_dict() if self.norm else None,
        }

    def save(self, path: str | Path) -> Path:
        """Write weights to ``path`` and metadata beside it (``.json``)."""
        if not self.trained:
            raise AssistError("save: the assistant is not trained")
        return save_checkpoint(path, {"policy": self.policy.state_dict()}, self.metadata())

    @classmethod
    def load(cls, path: str | Path) -> DAgger:
        """Read a checkpoint of this kind (AssistError when missing, corrupt or mismatched)."""
        meta_path = Path(path).with_suffix(".json")
        try:
            meta = json.loads(meta_path.read_text())
            if meta.get("kind") != cls.name or meta.get("format") != FORMAT_VERSION:
                raise AssistError(
                    f"{meta_path}: a {meta.get('kind')!r} checkpoint, expected {cls.name!r}"
                )
            assistant = cls(DaggerConfig(**meta["config"]))
            assistant.norm = Normalizer.from_dict(meta["normalizer"])
            state = torch.load(Path(path), weights_only=True)
            assistant.policy.load_state_dict(state["policy"])
        except AssistError:
            raise
        except Exception as exc:
            raise AssistError(f"cannot load {cls.name} checkpoint {path}: {exc}") from exc
        assistant.policy.eval()
        assistant._fast = NumpyMLP(assistant.policy)
        assistant.reset()
        return assistant
