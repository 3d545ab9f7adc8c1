"""The one training recipe of every learned policy: the learned assistant, DAgger and Dropout.

All three predict the person's next action from the recorded steps
(:mod:`assist.steps`) with the same recipe (:class:`Recipe`): the same
minibatches of human-input steps, corrective labels (a state pushed off the
demonstration is labelled with the person's action plus a pull back), Adam
with a cosine-annealed learning rate, the same number of steps and batch
size. The only difference is what the policy sees (:func:`fit_policy`): the
state and a latent encoded from the history (the learned assistant and
Dropout, which is the same encoder-decoder), or the state alone (DAgger; the
state and the raw history summary is a named option, ``history``). The
recipe's settings are :class:`assist.recipe_config.Recipe`, one field of each
learner's config.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from assist.errors import AssistError
from assist.history import Normalizer
from assist.lean import FlatAdam, LeanMLP, lean_ok
from assist.minibatches import draw_steps, minibatches
from assist.networks import MLP, Encoder
from assist.recipe_config import TRAINERS, Recipe, check_trainer
from assist.steps import Steps

__all__ = ["TRAINERS", "Recipe", "annealed", "check_trainer", "fit_policy", "schedule"]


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


def schedule(lr: float, steps: int, final: float) -> list[float]:
    """The learning rate of each step under :func:`annealed`, computed as torch computes it.

    ``CosineAnnealingLR`` updates the rate by a recursion (its chainable form),
    not the closed form; this is that recursion in plain floats, equal to the
    scheduler's rates bit for bit (tested) without its per-step overhead.
    """
    if final >= 1.0:
        return [lr * 1.0] * steps
    t_max, eta = max(1, steps), lr * final
    out, rate = [], lr
    for epoch in range(steps):
        if epoch > 0:
            if (epoch - 1 - t_max) % (2 * t_max) == 0:
                rate = rate + (lr - eta) * (1 - math.cos(math.pi / t_max)) / 2
            else:
                rate = (1 + math.cos(math.pi * epoch / t_max)) / (
                    1 + math.cos(math.pi * (epoch - 1) / t_max)
                ) * (rate - eta) + eta
        out.append(rate)
    return out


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
    if recipe.trainer == "lean" and lean_ok(decoder, *([encoder.mlp] if encoder else [])):
        if encoder is not None:
            encoder.train()
        decoder.train()
        tensors = {"feats": feats, "q": q, "a": a, "rows": rows_t, "start": start}
        tensors["q_over_a"] = q_over_a
        with torch.no_grad():
            return policy_loop(
                encoder.mlp if encoder else None, decoder, tensors, recipe, steps, gen, history
            )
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


POLICY_CHUNK = 100
"""Gradient steps of :func:`policy_loop` whose random draws and minibatches are made at once."""


def policy_loop(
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
    the two differ only by float rounding. The draws of :data:`POLICY_CHUNK`
    steps are made first (nothing between them reads ``gen``), and everything
    that depends on the draws only (the minibatch rows, the history prefixes,
    the perturbed states and corrective labels) is gathered for all those steps
    at once; each step then runs the networks. Each of these values is the
    step-by-step loop's bit for bit (tested against it).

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
    nets = [decoder] if encoder is None else [decoder, encoder]
    lean = LeanMLP(nets)
    adam = FlatAdam(lean.flat, lean.grad)
    rates = schedule(recipe.lr, steps, recipe.lr_final)
    batch = recipe.batch
    latent = 0 if encoder is None else encoder.sizes[-1] // 2
    n_q = tensors["q"].shape[1]
    c_mean, c_lv = recipe.kl_weight / batch, 0.5 * recipe.kl_weight / batch
    # buffers every step writes into, and their column views, made once
    enc_out, log_var = torch.empty(batch, 2 * latent), torch.empty(batch, latent)
    mean, raw = enc_out[:, :latent], enc_out[:, latent:]
    grad_x = torch.empty(batch, n_q + latent)  # at the decoder's input
    y_out, d_y = torch.empty(batch, decoder.sizes[-1]), lean.output_grad(0, batch)
    grad_z = lean.output_grad(1, batch) if encoder is not None else torch.empty(batch, 0)
    d_z, grad_mean, grad_lv = grad_x[:, n_q:], grad_z[:, :latent], grad_z[:, latent:]
    squares: list[torch.Tensor] = []  # each step's summed squared error
    for first in range(0, steps, POLICY_CHUNK):
        n = min(POLICY_CHUNK, steps - first)
        draws = draw_steps(gen, n, batch, len(tensors["rows"]), latent, n_q, recipe.state_noise > 0)
        x_all, target_all, enc_all = minibatches(
            tensors,
            draws,
            latent,
            history,
            recipe.state_noise,
            recipe.correction_gain,
            recipe.earlier_prefix,
        )
        xs, targets = x_all.unbind(0), target_all.unbind(0)
        eps = draws[2]
        if enc_all is not None and eps is not None:
            encs, epss, zs = enc_all.unbind(0), eps.unbind(0), x_all[:, :, n_q:].unbind(0)
        for i in range(n):
            if enc_all is not None:
                _, enc_in = lean.forward(1, encs[i], out=enc_out)
                torch.clamp(raw, -6.0, 2.0, out=log_var)
                noise = epss[i] * torch.exp(0.5 * log_var)
                torch.add(mean, noise, out=zs[i])  # z, the decoder's latent input
            y, dec_in = lean.forward(0, xs[i], out=y_out)
            err = torch.sub(y, targets[i], out=d_y)
            squares.append((err * err).sum())
            # d recon / d y of the mean over the batch of the summed squared error
            err.mul_(2.0 / batch)
            if enc_all is None:
                lean.backward(0, dec_in, err)
            else:
                lean.backward(0, dec_in, err, need_input=True, input_out=grad_x)
                # z = mean + eps * exp(log_var / 2); kl = mean over rows of 0.5 * sum(...)
                torch.add(d_z, mean * c_mean, out=grad_mean)
                torch.add(d_z * noise * 0.5, (torch.exp(log_var) - 1.0) * c_lv, out=grad_lv)
                # the clamp passes the gradient where the raw value is within its bounds
                # (inclusive, as torch's): there the clamped value is the raw one
                grad_lv.masked_fill_(raw != log_var, 0.0)
                lean.backward(1, enc_in, grad_z)
            adam.step(rates[first + i])
    lean.write_back()
    losses: list[float] = []
    running = 0.0
    values = (torch.stack(squares) / batch).tolist() if squares else []
    for it, value in enumerate(values):
        running = value if it == 0 else 0.98 * running + 0.02 * value
        if (it + 1) % 100 == 0 or it == steps - 1:
            losses.append(running)
    return losses
