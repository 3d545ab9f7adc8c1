"""The lean loops before their draws were batched: the oracles of tests/test_lean_loops.py.

Copied from assist/recipe.py and assist/lean.py as they were at main 253ba0b (one
draw, one gather, one ``float`` per step); the batched loops must give the same
weights, losses and generator state.
"""

from __future__ import annotations

import torch
from torch import nn

from assist.lean import FlatAdam, LeanMLP
from assist.networks import MLP
from assist.recipe import Recipe, schedule


def old_policy_loop(
    encoder: MLP | None,
    decoder: MLP,
    tensors: dict[str, torch.Tensor],
    recipe: Recipe,
    steps: int,
    gen: torch.Generator,
    history: bool,
) -> list[float]:
    """The gradient loop of :func:`fit_policy` with the lean step (:mod:`assist.lean`).

    Draws the same random numbers in the same order as the autograd loop, so
    the two differ only by float rounding.

    Args:
        encoder: The encoder's MLP (None: no latent).
        decoder: The policy.
        tensors: ``feats``, ``q``, ``a``, ``rows``, ``start`` and ``q_over_a`` as
            :func:`assist.recipe.fit_policy` prepares them.
        recipe: The recipe.
        steps: Gradient steps.
        gen: The source of every random draw.
        history: Without an encoder, append the history summary to the state.

    Returns:
        The smoothed reconstruction loss every 100 steps and at the last step.
    """
    feats, q, a = tensors["feats"], tensors["q"], tensors["a"]
    rows_t, start, q_over_a = tensors["rows"], tensors["start"], tensors["q_over_a"]
    # per predicted row: its state and action, and its step, its interaction's start and
    # the span between them, so that a step gathers with two index_selects
    n_q = q.shape[1]
    qa_rows = torch.cat([q, a], dim=1).index_select(0, rows_t)
    steps_rows = torch.stack([rows_t, start, rows_t - start + 1], dim=1)
    nets = [decoder] if encoder is None else [decoder, encoder]
    lean = LeanMLP(nets)
    adam = FlatAdam(lean.flat, lean.grad)
    rates = schedule(recipe.lr, steps, recipe.lr_final)
    batch = recipe.batch
    latent = 0 if encoder is None else encoder.sizes[-1] // 2
    kl_w = recipe.kl_weight
    losses: list[float] = []
    running = 0.0
    for it in range(steps):
        pick = torch.randint(len(rows_t), (batch,), generator=gen)
        kss = steps_rows.index_select(0, pick)
        k = kss[:, 0]
        earlier = torch.rand(batch, generator=gen) < recipe.earlier_prefix
        frac = torch.rand(batch, generator=gen)
        qa = qa_rows.index_select(0, pick)
        q_in, target = qa[:, :n_q], qa[:, n_q:]
        if encoder is not None:
            j = torch.where(earlier, kss[:, 1] + (frac * kss[:, 2]).long(), k)
            out, enc_in = lean.forward(1, feats.index_select(0, j))
            mean, raw = out[:, :latent], out[:, latent:]
            log_var = raw.clamp(-6.0, 2.0)
            eps = torch.randn(mean.shape, generator=gen)
            noise = eps * torch.exp(0.5 * log_var)
            z = mean + noise
        if recipe.state_noise > 0:
            delta = torch.randn(q_in.shape, generator=gen) * recipe.state_noise
            q_in = q_in + delta
            target = target - recipe.correction_gain * delta * q_over_a
        if encoder is not None:
            x = torch.cat([q_in, z], dim=1)
        elif history:
            x = torch.cat([q_in, feats.index_select(0, k)], dim=1)
        else:
            x = q_in
        y, dec_in = lean.forward(0, x)
        err = y - target
        value = float((err * err).sum() / batch)
        # d recon / d y of the mean over the batch of the summed squared error
        d_x = lean.backward(0, dec_in, err.mul_(2.0 / batch), need_input=encoder is not None)
        if encoder is not None and d_x is not None:
            d_z = d_x[:, n_q:]
            # z = mean + eps * exp(log_var / 2); kl = mean over rows of 0.5 * sum(...)
            d_mean = d_z + mean * (kl_w / batch)
            d_lv = d_z * noise * 0.5 + (torch.exp(log_var) - 1.0) * (0.5 * kl_w / batch)
            # the clamp passes the gradient where the raw value is within its bounds
            # (inclusive, as torch's): there the clamped value is the raw one
            d_lv.masked_fill_(raw != log_var, 0.0)
            lean.backward(1, enc_in, torch.cat([d_mean, d_lv], dim=1))
        adam.step(rates[it])
        running = value if it == 0 else 0.98 * running + 0.02 * value
        if (it + 1) % 100 == 0 or it == steps - 1:
            losses.append(running)
    lean.write_back()
    return losses


def old_discriminator_loop(
    discriminator: MLP,
    xp: torch.Tensor,
    xn: torch.Tensor,
    batch: int,
    rates: list[float],
    gen: torch.Generator,
) -> float:
    """The loop of :func:`assist.sari.training.fit_discriminator` with the lean step.

    Same draws in the same order as the autograd loop; binary cross-entropy of
    the logits against 1 for the positives and 0 for the negatives; one step
    per learning rate of ``rates`` (:func:`assist.recipe.schedule`).

    Returns:
        The smoothed loss at the last step.
    """
    lean = LeanMLP([discriminator])
    adam = FlatAdam(lean.flat, lean.grad)
    half = batch // 2
    targets = torch.cat([torch.ones(half), torch.zeros(half)]).unsqueeze(1)
    running = 0.0
    for it in range(len(rates)):
        ip = torch.randint(len(xp), (half,), generator=gen)
        ineg = torch.randint(len(xn), (half,), generator=gen)
        x = torch.cat([xp.index_select(0, ip), xn.index_select(0, ineg)])
        logits, inputs = lean.forward(0, x)
        value = float(nn.functional.binary_cross_entropy_with_logits(logits, targets))
        d_logits = torch.sigmoid(logits).sub_(targets).div_(2 * half)
        lean.backward(0, inputs, d_logits)
        adam.step(rates[it])
        running = value if it == 0 else 0.98 * running + 0.02 * value
    lean.write_back()
    return running
