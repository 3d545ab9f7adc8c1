"""The learned assistant's gradient loops: the encoder-decoder, then the discriminator.

Every random draw comes from the ``torch.Generator`` passed in, in a fixed
order, so a round of training is reproducible from its seed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from assist.errors import AssistError
from assist.history import Normalizer
from assist.networks import MLP, Encoder, auc
from assist.sari.config import SariConfig
from assist.sari.samples import Steps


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
    encoder: Encoder,
    decoder: MLP,
    norm: Normalizer,
    data: Steps,
    cfg: SariConfig,
    steps: int,
    gen: torch.Generator,
    progress: bool,
) -> list[float]:
    """Train the encoder and decoder to predict the human's action (paper Eq. 4-5).

    Args:
        encoder: The history encoder, trained in place.
        decoder: The action decoder, trained in place.
        norm: The normalizer the steps were stacked with.
        data: The recorded steps; only active ones are predicted.
        cfg: Batch size, learning rate, KL weight, prefix share, corrective labels.
        steps: Gradient steps.
        gen: The source of every random draw.
        progress: Show a tqdm bar.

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
    params = list(encoder.parameters()) + list(decoder.parameters())
    opt = torch.optim.Adam(params, lr=cfg.lr)
    sched = annealed(opt, steps, cfg.lr_final)
    losses: list[float] = []
    running = 0.0
    for it in tqdm(range(steps), desc="encoder/decoder", disable=not progress, leave=False):
        pick = torch.randint(len(rows), (cfg.batch,), generator=gen)
        k = rows_t[pick]
        # the latent comes from the history before k, or before an earlier step j
        s = start[pick]
        earlier = torch.rand(cfg.batch, generator=gen) < cfg.earlier_prefix
        frac = torch.rand(cfg.batch, generator=gen)
        j = torch.where(earlier, s + (frac * (k - s + 1).float()).long(), k)
        mean, log_var = encoder(feats[j])
        z = mean + torch.randn(mean.shape, generator=gen) * torch.exp(0.5 * log_var)
        q_in, target = q[k], a[k]
        if cfg.state_noise > 0:
            # Corrective labels: from a state pushed off the demonstration by delta, the
            # person's action plus a pull back towards it (gain [1/s], in physical units).
            delta = torch.randn(q_in.shape, generator=gen) * cfg.state_noise
            q_in = q_in + delta
            target = target - cfg.correction_gain * delta * q_over_a
        pred = decoder(torch.cat([q_in, z], dim=1))
        recon = ((pred - target) ** 2).sum(dim=1).mean()
        kl = 0.5 * (mean**2 + log_var.exp() - 1.0 - log_var).sum(dim=1).mean()
        loss = recon + cfg.kl_weight * kl
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        value = float(recon.detach())
        running = value if it == 0 else 0.98 * running + 0.02 * value
        if (it + 1) % 100 == 0 or it == steps - 1:
            losses.append(running)
    return losses


def discriminator_inputs(encoder: Encoder, decoder: MLP, data: Steps) -> torch.Tensor:
    """History, state, human action and how far it is from what the decoder predicts.

    The last part makes a person who pushes against the replicated behaviour
    look unseen, whatever the state: that is what returns control when the
    robot replicates the wrong task. Only active steps are used.
    """
    rows = data.active
    feats = torch.as_tensor(data.features[rows], dtype=torch.float32)
    q = torch.as_tensor(data.q[rows], dtype=torch.float32)
    a = torch.as_tensor(data.a[rows], dtype=torch.float32)
    with torch.no_grad():
        mean, _ = encoder(feats)
        predicted = decoder(torch.cat([q, mean], dim=1))
    return torch.cat([feats, q, a, a - predicted], dim=1)


def fit_discriminator(
    discriminator: MLP,
    xp: torch.Tensor,
    xn: torch.Tensor,
    cfg: SariConfig,
    steps: int,
    gen: torch.Generator,
    progress: bool,
) -> float:
    """Train the discriminator on balanced batches of seen and unseen behaviour (Eq. 6).

    Args:
        discriminator: Trained in place; one logit, positive for seen.
        xp: Inputs of the positives (:func:`discriminator_inputs`).
        xn: Inputs of the negatives.
        cfg: Batch size and learning rate.
        steps: Gradient steps.
        gen: The source of every random draw.
        progress: Show a tqdm bar.

    Returns:
        The smoothed loss at the last step.

    Raises:
        AssistError: If there are no positives or no negatives.
    """
    if len(xp) == 0 or len(xn) == 0:
        raise AssistError("fit: no human input steps to train the discriminator on")
    opt = torch.optim.Adam(discriminator.parameters(), lr=cfg.lr)
    sched = annealed(opt, steps, cfg.lr_final)
    bce = nn.BCEWithLogitsLoss()
    half = cfg.batch // 2
    targets = torch.cat([torch.ones(half), torch.zeros(half)])
    running = 0.0
    for it in tqdm(range(steps), desc="discriminator", disable=not progress, leave=False):
        ip = torch.randint(len(xp), (half,), generator=gen)
        ineg = torch.randint(len(xn), (half,), generator=gen)
        logits = discriminator(torch.cat([xp[ip], xn[ineg]])).squeeze(1)
        loss = bce(logits, targets)
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        value = float(loss.detach())
        running = value if it == 0 else 0.98 * running + 0.02 * value
    return running


def discriminator_auc(discriminator: MLP, xp: torch.Tensor, xn: torch.Tensor) -> float:
    """Area under the ROC curve of the discriminator's scores, positives against negatives."""
    with torch.no_grad():
        sp = discriminator(xp).squeeze(1).numpy()
        sn = discriminator(xn).squeeze(1).numpy()
    return auc(sp, sn)
