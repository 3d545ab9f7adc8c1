"""The lean loops and layers before the draws were batched: oracles of tests/test_lean_loops.py.

Copied from assist/recipe.py and assist/lean.py as they were at main 253ba0b (one
draw, one gather, one ``float`` per step, new tensors for every layer); the
batched loops must give the same weights, losses and generator state.
"""

from __future__ import annotations

import torch
from torch import nn

from assist.lean import FlatAdam
from assist.networks import MLP
from assist.recipe import Recipe, schedule

_TANH_BACKWARD = torch.ops.aten.tanh_backward
"""``g * (1 - y * y)`` for the output ``y`` of a tanh, in one kernel (what autograd runs)."""


class OldLeanMLP:
    """The layers of a dropout-free :class:`MLP` as views into one flat parameter buffer.

    Args:
        mlps: The networks trained together; their parameters are copied into
            the buffer in order (write them back with :meth:`write_back`).
    """

    def __init__(self, mlps: list[MLP]) -> None:
        linears = [[m for m in mlp.net if isinstance(m, nn.Linear)] for mlp in mlps]
        self._modules = [lin for group in linears for lin in group]
        total = sum(lin.weight.numel() + lin.bias.numel() for lin in self._modules)
        self.flat = torch.empty(total, dtype=torch.float32)
        self.grad = torch.zeros(total, dtype=torch.float32)
        self.layers: list[list[tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]]] = []
        offset = 0
        for group in linears:
            views = []
            for lin in group:
                shapes = (lin.weight.shape, lin.bias.shape)
                views_of = []
                for buf in (self.flat, self.grad):
                    n_w = lin.weight.numel()
                    w = buf[offset : offset + n_w].view(shapes[0])
                    b = buf[offset + n_w : offset + n_w + lin.bias.numel()].view(shapes[1])
                    views_of.append((w, b))
                with torch.no_grad():
                    views_of[0][0].copy_(lin.weight)
                    views_of[0][1].copy_(lin.bias)
                views.append((views_of[0][0], views_of[0][1], views_of[1][0], views_of[1][1]))
                offset += lin.weight.numel() + lin.bias.numel()
            self.layers.append(views)

    def forward(self, net: int, x: torch.Tensor) -> tuple[torch.Tensor, list[torch.Tensor]]:
        """Output of network ``net`` on ``x`` and the inputs of each of its layers."""
        inputs = [x]
        h = x
        layers = self.layers[net]
        last = len(layers) - 1
        for i, (w, b, _, _) in enumerate(layers):
            h = torch.addmm(b, h, w.t())
            if i < last:
                h = torch.tanh(h)
                inputs.append(h)
        return h, inputs

    def backward(
        self, net: int, inputs: list[torch.Tensor], d_out: torch.Tensor, need_input: bool = False
    ) -> torch.Tensor | None:
        """Write the gradient of network ``net`` into the buffer, from the output's gradient.

        Args:
            net: Which network.
            inputs: Its layers' inputs from :meth:`forward`.
            d_out: Gradient of the loss with respect to the output.
            need_input: Also return the gradient with respect to the input.
        """
        layers = self.layers[net]
        d = d_out
        for i in range(len(layers) - 1, -1, -1):
            w, _, gw, gb = layers[i]
            h = inputs[i]
            torch.mm(d.t(), h, out=gw)
            torch.sum(d, dim=0, out=gb)
            if i > 0:
                # through the layer, then through the tanh that made its input
                d = _TANH_BACKWARD(torch.mm(d, w), h)
            elif need_input:
                return torch.mm(d, w)
        return None

    def write_back(self) -> None:
        """Copy the buffer into the modules' parameters."""
        with torch.no_grad():
            for lin, (w, b, _, _) in zip(
                self._modules, [v for group in self.layers for v in group], strict=True
            ):
                lin.weight.copy_(w)
                lin.bias.copy_(b)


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
    lean = OldLeanMLP(nets)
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
    lean = OldLeanMLP([discriminator])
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
