"""The authors' learned assistant: their encoder, decoder, discriminator and blend.

Fit (:meth:`AuthorsAssistant.fit`): the encoder-decoder regresses the lookahead
labels of :func:`assist.authors.samples.policy_samples` (MSE), the
discriminator separates seen from deformed states (cross-entropy), each with
Adam and a step decay of the learning rate, ``epochs`` passes in minibatches of
a share of the data, reshuffled every pass. No normalisation of inputs.

Act: every control step, from the start and the current joint positions only,
``z = E(start, q)``, the proposal ``gain * D(z, q)`` and ``beta = C = P(seen)``;
beta is 0 until ``start_delay`` has passed since the trial began, with or
without input. The loop's blend ``beta a_R + (1 - beta) a_H`` is then the
authors' ``C * 2.5 * a_R + (1 - C) * a_H``.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from assist.authors.config import AuthorsConfig
from assist.authors.samples import (
    discriminator_input,
    discriminator_samples,
    encoder_input,
    policy_samples,
)
from assist.base import Assistant, FitReport
from assist.data import Interaction
from assist.errors import AssistError
from assist.networks import MLP, NumpyMLP, save_checkpoint, set_seed_locally

FORMAT_VERSION = 1
"""Version of the checkpoint metadata written by :meth:`AuthorsAssistant.save`."""


def network(sizes: Sequence[int], dropout: float = 0.0) -> MLP:
    """A tanh perceptron with the authors' dropout: after each hidden tanh, not before it.

    Without dropout it is :class:`assist.networks.MLP` itself (same layers, same
    initial weights); with it, each hidden ``tanh`` is followed by a dropout layer,
    as in their dropout baseline's encoder and decoder.
    """
    mlp = MLP(sizes)
    if dropout > 0:
        layers: list[nn.Module] = []
        for layer in mlp.net:
            layers.append(layer)
            if isinstance(layer, nn.Tanh):
                layers.append(nn.Dropout(dropout))
        mlp.net = nn.Sequential(*layers)
        mlp.dropout = dropout
    return mlp


def _epochs(
    params: Sequence[nn.Parameter],
    loss_of: Any,
    n: int,
    cfg: AuthorsConfig,
    lr: float,
    gen: torch.Generator,
) -> list[float]:
    """Adam with a step decay, ``cfg.epochs`` shuffled passes; the last batch's loss per epoch."""
    opt = torch.optim.Adam(params, lr=lr)
    decay = torch.optim.lr_scheduler.StepLR(opt, step_size=cfg.lr_step, gamma=cfg.lr_gamma)
    batch = max(1, int(n * cfg.batch_share))
    losses = []
    for _ in range(cfg.epochs):
        order = torch.randperm(n, generator=gen)
        loss = torch.zeros(())
        for first in range(0, n, batch):
            opt.zero_grad()
            loss = loss_of(order[first : first + batch])
            loss.backward()
            opt.step()
        decay.step()
        losses.append(float(loss.detach()))
    return losses


class AuthorsAssistant(Assistant):
    """The assistant the authors' public code ran (``recipe: authors``).

    Args:
        config: The recipe's choices.
    """

    name = "authors"

    def __init__(self, config: AuthorsConfig | None = None) -> None:
        self.config = config or AuthorsConfig()
        cfg = self.config
        n_in = 7 if cfg.encoder_input == "current" else 14
        n_disc = 6 if cfg.discriminator_input == "start_current_ee" else 14
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(cfg.seed)
            if cfg.policy == "latent":
                self.encoder: MLP | None = network(
                    [n_in, *cfg.encoder_hidden, cfg.latent], cfg.dropout
                )
                dec_in = cfg.latent + 7
            else:
                self.encoder = None
                dec_in = n_in
            self.decoder = network([dec_in, *cfg.decoder_hidden, 7], cfg.dropout)
            self.discriminator = MLP([n_disc, *cfg.discriminator_hidden, 2])
        self.trained_on = 0
        self.dt: float | None = None
        self._fast: tuple[NumpyMLP | None, NumpyMLP, NumpyMLP] | None = None
        self.reset()

    # ------------------------------------------------------------------ training
    def fit(self, interactions: Sequence[Interaction]) -> FitReport:
        """Train the encoder-decoder and the discriminator from scratch on ``interactions``.

        Raises:
            AssistError: If there are no interactions, their control periods differ,
                or none is longer than the lookahead.
        """
        if not interactions:
            raise AssistError("authors' recipe: fit needs at least one interaction")
        dts = {inter.dt for inter in interactions}
        if len(dts) != 1:
            raise AssistError(f"authors' recipe: interactions of different dt {sorted(dts)}")
        began = time.perf_counter()
        cfg = self.config
        rng = np.random.default_rng(cfg.seed)
        inputs, states, labels = policy_samples(interactions, cfg, rng)
        rows, classes = discriminator_samples(interactions, cfg, rng)
        x = torch.as_tensor(inputs, dtype=torch.float32)
        s = torch.as_tensor(states, dtype=torch.float32)
        y = torch.as_tensor(labels, dtype=torch.float32)
        c_in = torch.as_tensor(rows, dtype=torch.float32)
        c_out = torch.as_tensor(classes)
        mse, xent = nn.MSELoss(), nn.CrossEntropyLoss()
        with torch.random.fork_rng(devices=[]):
            gen = set_seed_locally(cfg.seed)
            self.decoder.train()
            params = list(self.decoder.parameters())
            if self.encoder is not None:
                self.encoder.train()
                params += list(self.encoder.parameters())

            def policy_loss(idx: torch.Tensor) -> torch.Tensor:
                loss: torch.Tensor = mse(self._policy(x[idx], s[idx]), y[idx])
                return loss

            def disc_loss(idx: torch.Tensor) -> torch.Tensor:
                loss: torch.Tensor = xent(self.discriminator(c_in[idx]), c_out[idx])
                return loss

            losses = _epochs(params, policy_loss, len(x), cfg, cfg.lr, gen)
            disc = _epochs(
                list(self.discriminator.parameters()),
                disc_loss,
                len(c_in),
                cfg,
                cfg.discriminator_lr,
                gen,
            )
            self.decoder.eval()
            if self.encoder is not None:
                self.encoder.eval()
        self.dt = next(iter(dts))
        self.trained_on = len(interactions)
        self._fast = (
            NumpyMLP(self.encoder) if self.encoder is not None else None,
            NumpyMLP(self.decoder),
            NumpyMLP(self.discriminator),
        )
        self.reset()
        return FitReport(
            interactions=len(interactions),
            seconds=time.perf_counter() - began,
            losses=tuple(losses),
            metrics={"discriminator_loss": disc[-1], "samples": float(len(x))},
        )

    def _policy(self, x: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
        if self.encoder is None:
            out: torch.Tensor = self.decoder(x)
            return out
        z = self.encoder(x)
        out = self.decoder(torch.cat([z, s], dim=-1))
        return out

    # ------------------------------------------------------------------ control
    @property
    def trained(self) -> bool:
        """Whether :meth:`fit` has run."""
        return self._fast is not None

    def reset(self) -> None:
        """A new trial: the next step's joint positions are its start pose."""
        self.start: np.ndarray | None = None
        self.steps = 0
        self.confidence = 0.0

    def delay_steps(self) -> int:
        """Control steps of the human-only start."""
        if self.dt is None:
            raise AssistError("authors' recipe: the control period is known once fit")
        return round(self.config.start_delay / self.dt)

    def proposal(self, q: np.ndarray) -> tuple[np.ndarray, float]:
        """The robot's command ``gain * D(E(start, q), q)`` [rad/s] and the confidence C."""
        if self._fast is None or self.start is None:
            raise AssistError("authors' recipe: act before fit (or before the first step)")
        enc, dec, disc = self._fast
        cfg = self.config
        x = encoder_input(self.start, q, cfg.encoder_input)[0]
        inp = x if enc is None else np.concatenate([enc(x), q])
        a_r = cfg.gain * dec(inp)
        logits = disc(discriminator_input(self.start, q, cfg.discriminator_input)[0])
        seen = float(1.0 / (1.0 + np.exp(logits[1] - logits[0])))  # softmax, class 0
        return a_r, seen

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """``(gain * D(z, q), C)``, with beta 0 during the human-only start."""
        q = np.asarray(q, dtype=float)
        if self.start is None:
            self.start = q.copy()
        a_r, seen = self.proposal(q)
        self.confidence = seen
        beta = seen if self.steps >= self.delay_steps() else 0.0
        self.steps += 1
        return a_r, beta

    # ------------------------------------------------------------------ checkpoints
    def metadata(self) -> dict[str, Any]:
        """The config, the control period and how much data, without the weights."""
        return {
            "kind": self.name,
            "format": FORMAT_VERSION,
            "config": self.config.to_dict(),
            "dt": self.dt,
            "trained_on": self.trained_on,
            "torch": torch.__version__,
        }

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (weights, ``.pt``) and ``path`` with suffix ``.json`` (metadata)."""
        if not self.trained:
            raise AssistError("save: the assistant is not trained")
        state = {"decoder": self.decoder.state_dict()}
        state["discriminator"] = self.discriminator.state_dict()
        if self.encoder is not None:
            state["encoder"] = self.encoder.state_dict()
        return save_checkpoint(path, state, self.metadata())

    @classmethod
    def load(cls, path: str | Path) -> AuthorsAssistant:
        """Read a checkpoint written by :meth:`save`.

        Raises:
            AssistError: If a file is missing or corrupt, or holds another kind or format.
        """
        meta_path = Path(path).with_suffix(".json")
        try:
            meta = json.loads(meta_path.read_text())
            state = torch.load(Path(path), weights_only=True)
        except (OSError, ValueError, RuntimeError) as exc:
            raise AssistError(f"cannot read checkpoint {path}: {exc}") from exc
        if meta.get("kind") != cls.name or meta.get("format") != FORMAT_VERSION:
            raise AssistError(f"{meta_path}: not an {cls.name!r} checkpoint of format 1")
        out = cls(AuthorsConfig.from_dict(meta["config"]))
        for name, net in (("encoder", out.encoder), ("decoder", out.decoder)):
            if net is not None:
                net.load_state_dict(state[name])
        out.discriminator.load_state_dict(state["discriminator"])
        out.decoder.eval()
        if out.encoder is not None:
            out.encoder.eval()
        out.dt, out.trained_on = meta["dt"], meta["trained_on"]
        out._fast = (
            NumpyMLP(out.encoder) if out.encoder is not None else None,
            NumpyMLP(out.decoder),
            NumpyMLP(out.discriminator),
        )
        return out
