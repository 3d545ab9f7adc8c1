"""The lean gradient step: hand-written forward and backward of the tanh MLPs, one fused Adam.

Training the small networks of :mod:`assist.networks` with autograd costs torch's
per-operation overhead (the graph, the module calls, the per-tensor optimizer),
not arithmetic. This module does the same step without it: every parameter of
the networks being trained lives in one flat buffer (a view per layer), the
forward pass keeps its activations, the backward pass is written out for
``tanh`` layers, and Adam updates the whole buffer in one fused kernel call,
on the learning rates of the same cosine schedule (:func:`assist.recipe.schedule`).
Same loss, same gradient to float precision, same Adam update as
``torch.optim.Adam`` (tested against autograd, finite differences and the
optimizer); the weights are written back into the modules when the fit ends.
Dropout is not written out: a network with dropout trains with autograd.
"""

from __future__ import annotations

import torch
from torch import nn

from assist.networks import MLP

_TANH_BACKWARD = torch.ops.aten.tanh_backward.grad_input
"""``g * (1 - y * y)`` for the output ``y`` of a tanh, in one kernel (what autograd runs),
written into a given tensor."""


class LeanMLP:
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
        # the transposed weight views the forward pass multiplies by, made once
        self._forward = [[(w.t(), b) for w, b, _, _ in views] for views in self.layers]
        self._work: dict[tuple[int, int], tuple[list[torch.Tensor], ...]] = {}

    def _workspace(self, net: int, rows: int) -> tuple[list[torch.Tensor], ...]:
        """Network ``net``'s hidden activations and gradients for ``rows`` samples, made once.

        Returns:
            The activations (one per hidden layer), the gradients at them and at
            the output (:meth:`output_grad`), and those gradients' transposes.
        """
        key = (net, rows)
        if key not in self._work:
            widths = [w.shape[0] for w, _, _, _ in self.layers[net]]
            acts = [torch.empty(rows, width) for width in widths[:-1]]
            grads = [torch.empty(rows, width) for width in widths]
            self._work[key] = (acts, grads, [g.t() for g in grads])
        return self._work[key]

    def output_grad(self, net: int, rows: int) -> torch.Tensor:
        """A buffer for the gradient at network ``net``'s output, (rows, outputs).

        :meth:`backward` from this buffer skips transposing it (made once).
        """
        return self._workspace(net, rows)[1][-1]

    def forward(
        self, net: int, x: torch.Tensor, out: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, list[torch.Tensor]]:
        """Output of network ``net`` on ``x`` and the inputs of each of its layers.

        The hidden activations live in a workspace per network and batch size:
        they stay valid until the next forward pass of the same network on as
        many rows (what a gradient step needs).

        Args:
            net: Which network.
            x: Its input (rows are samples).
            out: Where to write the output (a new tensor if None).
        """
        acts = self._workspace(net, len(x))[0]
        h = x
        layers = self._forward[net]
        last = len(layers) - 1
        for i, (w_t, b) in enumerate(layers):
            if i < last:
                h = torch.addmm(b, h, w_t, out=acts[i]).tanh_()
            else:
                h = torch.addmm(b, h, w_t, out=out)
        return h, [x, *acts]

    def backward(
        self,
        net: int,
        inputs: list[torch.Tensor],
        d_out: torch.Tensor,
        need_input: bool = False,
        input_out: torch.Tensor | None = None,
    ) -> torch.Tensor | None:
        """Write the gradient of network ``net`` into the buffer, from the output's gradient.

        Args:
            net: Which network.
            inputs: Its layers' inputs from :meth:`forward`.
            d_out: Gradient of the loss with respect to the output.
            need_input: Also return the gradient with respect to the input.
            input_out: Where to write that gradient (a new tensor if None).
        """
        _, grads, grads_t = self._workspace(net, len(d_out))
        layers = self.layers[net]
        d, d_t = d_out, grads_t[-1] if d_out is grads[-1] else d_out.t()
        for i in range(len(layers) - 1, -1, -1):
            w, _, gw, gb = layers[i]
            h = inputs[i]
            torch.mm(d_t, h, out=gw)
            torch.sum(d, dim=0, out=gb)
            if i > 0:
                # through the layer, then through the tanh that made its input (in place)
                below = torch.mm(d, w, out=grads[i - 1])
                _TANH_BACKWARD(below, h, grad_input=below)
                d, d_t = below, grads_t[i - 1]
            elif need_input:
                return torch.mm(d, w, out=input_out)
        return None

    def write_back(self) -> None:
        """Copy the buffer into the modules' parameters."""
        with torch.no_grad():
            for lin, (w, b, _, _) in zip(
                self._modules, [v for group in self.layers for v in group], strict=True
            ):
                lin.weight.copy_(w)
                lin.bias.copy_(b)


class FlatAdam:
    """``torch.optim.Adam`` (default betas and eps, no weight decay) on one flat buffer.

    One call of torch's fused CPU Adam kernel (``torch._fused_adam_``, what
    ``Adam(fused=True)`` runs) per step, without the optimizer's per-step
    bookkeeping; equal to ``torch.optim.Adam`` to float rounding (tested).
    """

    def __init__(
        self, params: torch.Tensor, grad: torch.Tensor, betas: tuple[float, float] = (0.9, 0.999)
    ) -> None:
        self.params, self.grad = params, grad
        self.m = torch.zeros_like(params)
        self.v = torch.zeros_like(params)
        self.betas = betas
        self.eps = 1e-8
        self._step = torch.zeros((), dtype=torch.float32)

    def step(self, lr: float) -> None:
        """One update at learning rate ``lr``."""
        self._step += 1
        torch._fused_adam_(
            [self.params],
            [self.grad],
            [self.m],
            [self.v],
            [],
            [self._step],
            lr=lr,
            beta1=self.betas[0],
            beta2=self.betas[1],
            weight_decay=0.0,
            eps=self.eps,
            amsgrad=False,
            maximize=False,
        )


def lean_ok(*mlps: MLP) -> bool:
    """Whether the lean step can train these networks (no dropout in training)."""
    return all(mlp.dropout == 0 for mlp in mlps)


DISCRIMINATOR_CHUNK = 100
"""Steps of :func:`discriminator_loop` whose draws and minibatches are made at once."""


def discriminator_loop(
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
    per learning rate of ``rates`` (:func:`assist.recipe.schedule`). The draws
    of :data:`DISCRIMINATOR_CHUNK` steps are made first (nothing between them
    reads ``gen``) and their minibatches gathered at once; the losses, which
    only the returned running mean reads, are computed from the kept logits
    after the last step.

    Returns:
        The smoothed loss at the last step.
    """
    lean = LeanMLP([discriminator])
    adam = FlatAdam(lean.flat, lean.grad)
    half = batch // 2
    targets = torch.cat([torch.ones(half), torch.zeros(half)]).unsqueeze(1)
    kept: list[torch.Tensor] = []
    steps = len(rates)
    d_top = lean.output_grad(0, 2 * half)
    for first in range(0, steps, DISCRIMINATOR_CHUNK):
        n = min(DISCRIMINATOR_CHUNK, steps - first)
        ip = torch.empty(n, half, dtype=torch.long)
        ineg = torch.empty(n, half, dtype=torch.long)
        for p_i, n_i in zip(ip.unbind(0), ineg.unbind(0), strict=True):
            torch.randint(len(xp), (half,), generator=gen, out=p_i)
            torch.randint(len(xn), (half,), generator=gen, out=n_i)
        x_all = torch.cat(
            [
                xp.index_select(0, ip.reshape(-1)).view(n, half, -1),
                xn.index_select(0, ineg.reshape(-1)).view(n, half, -1),
            ],
            dim=1,
        )
        for i, x in enumerate(x_all.unbind(0)):
            logits, inputs = lean.forward(0, x)
            kept.append(logits)
            d_logits = torch.sigmoid(logits, out=d_top).sub_(targets).div_(2 * half)
            lean.backward(0, inputs, d_logits)
            adam.step(rates[first + i])
    lean.write_back()
    if not kept:
        return 0.0
    values = nn.functional.binary_cross_entropy_with_logits(
        torch.stack(kept), targets.expand(len(kept), -1, -1), reduction="none"
    )
    running = 0.0
    for it, value in enumerate(values.mean(dim=(1, 2)).tolist()):
        running = value if it == 0 else 0.98 * running + 0.02 * value
    return running
