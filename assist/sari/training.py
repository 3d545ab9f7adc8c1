"""The discriminator's gradient loop (the encoder-decoder's is :func:`assist.recipe.fit_policy`).

Every random draw comes from the ``torch.Generator`` passed in, in a fixed
order, so a round of training is reproducible from its seed.
"""

from __future__ import annotations

import torch
from torch import nn
from tqdm import tqdm

from assist.errors import AssistError
from assist.history import FEATURES
from assist.lean import discriminator_loop, lean_ok
from assist.networks import MLP, Encoder, auc
from assist.recipe import annealed, check_trainer, schedule
from assist.sari.config import SariConfig
from assist.steps import Steps


def discriminator_inputs(
    encoder: Encoder, decoder: MLP, data: Steps, residual: bool = True
) -> torch.Tensor:
    """History, state, human action and how far it is from what the decoder predicts.

    The last part makes a person who pushes against the replicated behaviour
    look unseen, whatever the state: that is what returns control when the
    robot replicates the wrong task. Only active steps are used. ``residual``
    False zeroes the last part (``SariConfig.disc_residual``).
    """
    rows = data.active
    feats = torch.as_tensor(data.features[rows], dtype=torch.float32)
    q = torch.as_tensor(data.q[rows], dtype=torch.float32)
    a = torch.as_tensor(data.a[rows], dtype=torch.float32)
    with torch.no_grad():
        mean = evaluate(encoder.mlp, feats)[:, : encoder.latent]  # Encoder's mean half
        predicted = evaluate(decoder, torch.cat([q, mean], dim=1))
    gap = a - predicted if residual else torch.zeros_like(a)
    return torch.cat([feats, q, a, gap], dim=1)


def evaluate(mlp: MLP, x: torch.Tensor) -> torch.Tensor:
    """``mlp(x)`` without dropout, each hidden activation computed in place.

    The same kernels as the module's forward pass (``nn.Linear`` is ``addmm``),
    so the same values bit for bit (tested), with one large temporary less per
    hidden layer; a network training with dropout is called as it is.
    """
    if mlp.training and mlp.dropout > 0:
        return mlp(x)
    linears = [m for m in mlp.net if isinstance(m, nn.Linear)]
    h = x
    for i, lin in enumerate(linears):
        h = torch.addmm(lin.bias, h, lin.weight.t())
        if i < len(linears) - 1:
            h.tanh_()
    return h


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
        cfg: Batch size, learning rate and its schedule, trainer.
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
    if check_trainer(cfg.recipe.trainer) == "lean" and lean_ok(discriminator):
        with torch.no_grad():
            return discriminator_loop(
                discriminator,
                xp,
                xn,
                cfg.recipe.batch,
                schedule(cfg.recipe.lr, steps, cfg.recipe.lr_final),
                gen,
            )
    opt = torch.optim.Adam(discriminator.parameters(), lr=cfg.recipe.lr)
    sched = annealed(opt, steps, cfg.recipe.lr_final)
    bce = nn.BCEWithLogitsLoss()
    half = cfg.recipe.batch // 2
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


def input_groups(disc_input: str) -> dict[str, slice]:
    """Where each group of inputs sits in the discriminator's input vector (``disc_input``)."""
    if disc_input == "positions":
        return {"start": slice(0, 3), "current": slice(3, 6)}
    f = FEATURES
    return {
        "history": slice(0, f),
        "state": slice(f, f + 7),
        "action": slice(f + 7, f + 14),
        "residual": slice(f + 14, f + 21),
    }
