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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from assist.base import Assistant, FitReport
from assist.data import Interaction
from assist.errors import AssistError
from assist.history import FEATURES, History, Normalizer
from assist.networks import MLP, NumpyMLP, save_checkpoint, set_seed_locally
from assist.recipe import fit_policy
from assist.recipe_config import Recipe, flat, nested
from assist.steps import stack

FORMAT_VERSION = 2
"""Version of the checkpoint metadata (2: the shared recipe, state-only input)."""

CHECKPOINT_LAYOUT = (
    *("hidden", "steps", "batch", "lr", "lr_final", "state_noise", "correction_gain"),
    *("history", "dropout", "beta", "warmup", "seed", "trainer"),
)
"""The keys of a checkpoint's ``config`` in their written order: flat, as format 2 was
first recorded (the recipe's latent terms, always 0 here, left out)."""


@dataclass(frozen=True)
class DaggerConfig:
    """Settings of the cloned policy (the recipe fields default to the learned assistant's).

    ``hidden``, ``history`` and ``dropout`` are what ``sari tune dagger`` chose (8
    configurations on tuning seeds 0-2, E1's final distance with 3 demonstrations;
    log: ``study/experiments/tuned/tune_dagger.json``).

    Attributes:
        hidden: Width of the hidden layers.
        steps: Gradient steps per training round.
        recipe: Minibatch size, learning rate and its schedule, corrective labels
            (``state_noise`` 0: plain behaviour cloning), trainer
            (:class:`assist.recipe_config.Recipe`, the learned assistant's without its
            latent terms, which must stay 0).
        history: Also feed the history summary (the paper's pi_R(s, tau)); False: the
            state only, so that the latent is the one difference to the learned assistant.
        dropout: Dropout probability on the hidden layers in training.
        beta: Share of control after the warm-up.
        warmup: Human input steps before the robot takes control.
        seed: Seed of the training.
    """

    hidden: int = 64
    steps: int = 2500
    recipe: Recipe = Recipe()
    history: bool = False
    dropout: float = 0.0
    beta: float = 0.9
    warmup: int = 10
    seed: int = 0

    def __post_init__(self) -> None:
        """Validate the ranges (a mapping for ``recipe`` overrides :class:`Recipe`'s defaults)."""
        if isinstance(self.recipe, dict):
            object.__setattr__(self, "recipe", Recipe(**self.recipe))
        if not isinstance(self.recipe, Recipe):
            raise AssistError(f"DaggerConfig.recipe must be a Recipe, got {self.recipe!r}")
        if not self.recipe.latent_free:
            raise AssistError(
                "DaggerConfig: the recipe's kl_weight and earlier_prefix act on a latent, "
                "which DAgger has not; they must be 0"
            )
        checks = {
            "hidden": self.hidden > 0,
            "steps": self.steps > 0,
            "dropout": 0 <= self.dropout < 1,
            "beta": 0 <= self.beta <= 1,
            "warmup": self.warmup >= 0,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise AssistError(f"DaggerConfig: out of range: {', '.join(bad)} ({self})")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form, flat (:data:`CHECKPOINT_LAYOUT`)."""
        out = flat(self)
        return {key: out[key] for key in CHECKPOINT_LAYOUT}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> DaggerConfig:
        """Inverse of :meth:`to_dict` (the flat recipe keys go back into ``recipe``)."""
        return cls(**nested(cls, data))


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
                None, self.policy, norm, data, cfg.recipe, cfg.steps, gen, progress, cfg.history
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
            "config": self.config.to_dict(),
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
            assistant = cls(DaggerConfig.from_dict(meta["config"]))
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
