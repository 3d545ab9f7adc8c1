"""The one training recipe of every learned policy: the learned assistant, DAgger and Dropout.

All three predict the person's next action from the recorded steps
(:mod:`assist.steps`) with the same recipe (:class:`Recipe`): the same
minibatches of human-input steps, corrective labels (a state pushed off the
demonstration is labelled with the person's action plus a pull back), Adam
with a cosine-annealed learning rate, the same number of steps and batch
size. The only difference is what the policy sees (:func:`fit_policy`): the
state and a latent encoded from the history (the learned assistant and
Dropout, which is the same encoder-decoder), or the state alone (DAgger; the
state and the raw history summary is a named option, ``history``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from assist.errors import AssistError
from assist.history import Normalizer
from assist.networks import MLP, Encoder
from assist.steps import Steps

RECIPE_FIELDS = ("steps", "batch", "lr", "lr_final", "state_noise", "correction_gain")
"""Settings every learner's config carries with equal defaults (tested)."""


@dataclass(frozen=True)
class Recipe:
    """How a policy is trained.

    Attributes:
        batch: Minibatch size [samples].
        lr: Adam learning rate at the first step.
        lr_final: Share of ``lr`` the cosine schedule reaches at the last step (1: constant).
        state_noise: Std of the training-state perturbation (normalized units) for
            corrective labels; 0 trains on the recorded states only.
        correction_gain: Gain [1/s] of the corrective pull back to the recorded state.
        kl_weight: Weight of the latent's KL divergence to the unit Gaussian (latent only).
        earlier_prefix: Share of samples whose latent comes from an earlier prefix
            (latent only).
    """

    batch: int
    lr: float
    lr_final: float
    state_noise: float
    correction_gain: float
    kl_weight: float = 0.0
    earlier_prefix: float = 0.0

    @classmethod
    def of(cls, config: Any) -> Recipe:
        """The recipe fields of a learner's config (missing latent-only fields are 0)."""
        return cls(
            batch=config.batch,
            lr=config.lr,
            lr_final=config.lr_final,
            state_noise=config.state_noise,
            correction_gain=config.correction_gain,
            kl_weight=getattr(config, "kl_weight", 0.0),
            earlier_prefix=getattr(config, "earlier_prefix", 0.0),
        )


def annealed(opt: torch.optim.Optimizer, steps: int, final: float) -> Any:
    """Cosine decay of the learning rate to ``final`` times its start over ``steps``.

    Ending at the full rate leaves the weights wherever the last noisy steps put
    them, and fits of the same data with different seeds then assist very
    differently; annealing makes the result depend on the data, not the seed.
    """
    if final >= 1.0:
        return torch.optim.lr_scheduler.LambdaLR(opt, lambda _: 1.0)
    start = opt.param_groups[0]["lr"]
    return torch.optim.lr_scheduler.CosineAnnealingLR(
        opt, T_max=max(1, steps), eta_min=start * final
    )


def fit_policy(
    encoder: Encoder | None,
    decoder: MLP,
    norm: Normalizer,
    data: Steps,
    recipe: Recipe,
    steps: int,
    gen: torch.Generator,
    progress: bool = False,
    history: bool = False,
) -> list[float]:
    """Train a policy to predict the human's action (paper Eq. 4-5 with a latent).

    With an ``encoder``, the decoder sees the state at step ``k`` and a latent
    sample encoded from the history before ``k`` (or, for a share
    ``earlier_prefix`` of samples, before an earlier step of the same
    interaction). Without one, it sees the state (and with ``history`` the
    history summary before ``k`` too).

    Args:
        encoder: The history encoder, trained in place (None: no latent).
        decoder: The policy, trained in place.
        norm: The normalizer the steps were stacked with.
        data: The recorded steps; only active ones are predicted.
        recipe: Batch, learning rate and its schedule, corrective labels, latent terms.
        steps: Gradient steps.
        gen: The source of every random draw (drawn in the same order for every learner).
        progress: Show a tqdm bar.
        history: Without an encoder, append the history summary to the state.

    Returns:
        The smoothed reconstruction loss every 100 steps and at the last step.

    Raises:
        AssistError: If no step has human input.
    """
    rows = np.flatnonzero(data.active)
    if len(rows) == 0:
        raise AssistError("fit: the interactions contain no human input")
    feats = torch.as_tensor(data.features, dtype=torch.float32)
    q = torch.as_tensor(data.q, dtype=torch.float32)
    a = torch.as_tensor(data.a, dtype=torch.float32)
    rows_t = torch.as_tensor(rows)
    q_over_a = torch.as_tensor(norm.q_scale / norm.a_scale, dtype=torch.float32)
    start = torch.as_tensor(data.start[rows])
    params = list(decoder.parameters())
    if encoder is not None:
        params = list(encoder.parameters()) + params
        encoder.train()
    decoder.train()
    # foreach: the multi-tensor Adam, equal to the per-tensor loop bit for bit, faster
    opt = torch.optim.Adam(params, lr=recipe.lr, foreach=True)
    sched = annealed(opt, steps, recipe.lr_final)
    batch = recipe.batch
    losses: list[float] = []
    running = 0.0
    for it in tqdm(range(steps), desc="policy", disable=not progress, leave=False):
        pick = torch.randint(len(rows), (batch,), generator=gen)
        k = rows_t[pick]
        s = start[pick]
        earlier = torch.rand(batch, generator=gen) < recipe.earlier_prefix
        frac = torch.rand(batch, generator=gen)
        z: torch.Tensor | None = None
        kl = torch.zeros(())
        if encoder is not None:
            # the latent comes from the history before k, or before an earlier step j
            j = torch.where(earlier, s + (frac * (k - s + 1).float()).long(), k)
            mean, log_var = encoder(feats[j])
            z = mean + torch.randn(mean.shape, generator=gen) * torch.exp(0.5 * log_var)
            kl = 0.5 * (mean**2 + log_var.exp() - 1.0 - log_var).sum(dim=1).mean()
        q_in, target = q[k], a[k]
        if recipe.state_noise > 0:
            # Corrective labels: from a state pushed off the demonstration by delta, the
            # person's action plus a pull back towards it (gain [1/s], in physical units).
            delta = torch.randn(q_in.shape, generator=gen) * recipe.state_noise
            q_in = q_in + delta
            target = target - recipe.correction_gain * delta * q_over_a
        if z is not None:
            x = torch.cat([q_in, z], dim=1)
        elif history:
            x = torch.cat([q_in, feats[k]], dim=1)
        else:
            x = q_in
        recon = ((decoder(x) - target) ** 2).sum(dim=1).mean()
        loss = recon + recipe.kl_weight * kl if encoder is not None else recon
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        value = float(recon.detach())
        running = value if it == 0 else 0.98 * running + 0.02 * value
        if (it + 1) % 100 == 0 or it == steps - 1:
            losses.append(running)
    return losses
