"""Imitation baseline without a latent: DAgger (Ross et al. 2011).

:class:`DAgger` clones the human straight from the same history summary the
learned assistant uses (:mod:`assist.history`) plus the state to the action,
with no latent task in between, on all the data aggregated so far, and blends
its action with a fixed ``beta`` once the human-only start is over.
:class:`assist.dropout.DropoutDAgger` builds on it with an arbitration that
follows the policy's own uncertainty. :class:`DaggerConfig` configures both.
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
from tqdm import tqdm

from assist.base import Assistant, FitReport
from assist.data import Interaction
from assist.errors import AssistError
from assist.history import FEATURES, History, Normalizer, batch_features
from assist.networks import MLP, NumpyMLP, save_checkpoint, set_seed_locally

FORMAT_VERSION = 1


@dataclass(frozen=True)
class DaggerConfig:
    """Settings of the cloned policy.

    Attributes:
        hidden: Width of the hidden layers.
        steps: Gradient steps per training round.
        batch: Minibatch size.
        lr: Adam learning rate.
        dropout: Dropout probability (DropoutDAgger keeps it on at run time).
        beta: Share of control of plain DAgger after the warm-up.
        warmup: Human input steps before the robot takes control.
        samples: DropoutDAgger: action samples per step.
        quantile: DropoutDAgger: quantile of the training spread used as threshold.
        beta_max: DropoutDAgger: share of control when confident.
        state_noise: Std of the training-state perturbation for corrective labels
            (normalized units); 0, plain behaviour cloning as published, by default.
        correction_gain: Gain [1/s] of the corrective labels.
        seed: Seed of the training.
    """

    hidden: int = 128
    steps: int = 2500
    batch: int = 128
    lr: float = 3e-3
    dropout: float = 0.1
    beta: float = 0.9
    warmup: int = 10
    samples: int = 10
    quantile: float = 0.95
    beta_max: float = 0.9
    state_noise: float = 0.0
    correction_gain: float = 2.0
    seed: int = 0

    def __post_init__(self) -> None:
        """Validate the ranges."""
        checks = {
            "hidden": self.hidden > 0,
            "steps": self.steps > 0,
            "batch": self.batch > 1,
            "dropout": 0 <= self.dropout < 1,
            "beta": 0 <= self.beta <= 1,
            "samples": self.samples >= 2,
            "quantile": 0 < self.quantile <= 1,
            "beta_max": 0 <= self.beta_max <= 1,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise AssistError(f"DaggerConfig: out of range: {', '.join(bad)}")


class DAgger(Assistant):
    """Behaviour cloning from (state, history) to action, with a fixed arbitration."""

    name = "dagger"

    def __init__(self, config: DaggerConfig | None = None) -> None:
        self.config = config or DaggerConfig()
        self._build()
        self.norm: Normalizer | None = None
        self._fast: NumpyMLP | None = None
        self._history: History | None = None
        self.inputs = 0
        self.threshold = float("nan")

    def _build(self) -> None:
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.config.seed)
            h = self.config.hidden
            self.policy = MLP([7 + FEATURES, h, h, 7], dropout=self.config.dropout)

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
        return np.concatenate([self.norm.q(q), self._history.features])

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """The cloned action, blended at ``beta`` after the warm-up."""
        if self._fast is None or self.norm is None or self._history is None:
            return np.zeros(7), 0.0
        a_r = self._fast(self._inputs(q)) * self.norm.a_scale
        beta = self._beta(q, a_h)
        if self._history.update(q, a_h):
            self.inputs += 1
        return a_r, beta

    def _beta(self, q: np.ndarray, a_h: np.ndarray) -> float:
        return self.config.beta if self.inputs >= self.config.warmup else 0.0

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
        xs, ys = [], []
        for inter in interactions:
            q, a_h = np.asarray(inter.q), np.asarray(inter.a_h)
            active = np.any(a_h != 0.0, axis=1)
            feats = batch_features(norm, q, a_h)
            xs.append(np.concatenate([norm.q(q), feats], axis=1)[active])
            ys.append(norm.a(a_h)[active])
        x = torch.as_tensor(np.concatenate(xs), dtype=torch.float32)
        y = torch.as_tensor(np.concatenate(ys), dtype=torch.float32)
        if len(x) == 0:
            raise AssistError("fit: the interactions contain no human input")
        losses: list[float] = []
        q_over_a = torch.as_tensor(norm.q_scale / norm.a_scale, dtype=torch.float32)
        with torch.random.fork_rng(devices=[]):
            gen = set_seed_locally(cfg.seed + len(interactions))
            opt = torch.optim.Adam(self.policy.parameters(), lr=cfg.lr)
            self.policy.train()
            running = 0.0
            for it in tqdm(range(cfg.steps), desc=self.name, disable=not progress, leave=False):
                pick = torch.randint(len(x), (cfg.batch,), generator=gen)
                xb, yb = x[pick], y[pick]
                if cfg.state_noise > 0:  # the same corrective labels as the learned assistant
                    delta = torch.randn((cfg.batch, 7), generator=gen) * cfg.state_noise
                    xb = torch.cat([xb[:, :7] + delta, xb[:, 7:]], dim=1)
                    yb = yb - cfg.correction_gain * delta * q_over_a
                loss = ((self.policy(xb) - yb) ** 2).sum(dim=1).mean()
                opt.zero_grad()
                loss.backward()
                opt.step()
                value = float(loss.detach())
                running = value if it == 0 else 0.98 * running + 0.02 * value
                if (it + 1) % 100 == 0 or it == cfg.steps - 1:
                    losses.append(running)
            metrics = self._calibrate(x, gen)
        self.policy.eval()
        self._fast = NumpyMLP(self.policy)
        self.reset()
        return FitReport(len(interactions), time.perf_counter() - t0, tuple(losses), metrics)

    def _calibrate(self, x: torch.Tensor, gen: torch.Generator) -> dict[str, float]:
        return {}

    # ------------------------------------------------------------------ checkpoints
    def metadata(self) -> dict[str, Any]:
        """Sizes, normalizer and threshold (no weights)."""
        return {
            "kind": self.name,
            "format": FORMAT_VERSION,
            "config": asdict(self.config),
            "normalizer": self.norm.to_dict() if self.norm else None,
            "threshold": self.threshold,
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
            assistant.threshold = float(meta.get("threshold", float("nan")))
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
