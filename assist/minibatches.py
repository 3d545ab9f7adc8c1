"""The random draws and minibatches of a chunk of the lean policy loop's steps, made at once.

:func:`assist.recipe.policy_loop` draws the random numbers of a chunk of steps
first (:func:`draw_steps`; nothing between them reads the generator, so these
are the step-by-step loop's numbers), then gathers what depends on the draws
only, for every step of the chunk in one call per operation
(:func:`minibatches`): the rows, the history prefixes, the perturbed states and
the corrective labels, each equal to the step-by-step value bit for bit.
"""

from __future__ import annotations

import torch


def draw_steps(
    gen: torch.Generator, n: int, batch: int, n_rows: int, latent: int, n_q: int, noisy: bool
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None, torch.Tensor | None]:
    """The random draws of ``n`` steps of :func:`assist.recipe.policy_loop`, in its order.

    Per step: the minibatch's rows, the earlier-prefix coin and fraction (one
    call of two rows, the two calls' numbers), the latent noise (with a latent)
    and the state perturbation (with ``noisy``), each written into its step's
    slice of one tensor.

    Returns:
        ``pick`` (n, batch), ``uniform`` (n, 2, batch), ``eps`` (n, batch, latent)
        or None, ``delta`` (n, batch, n_q) or None, the last unscaled.
    """
    pick = torch.empty(n, batch, dtype=torch.long)
    uniform = torch.empty(n, 2, batch)
    eps = torch.empty(n, batch, latent) if latent else None
    delta = torch.empty(n, batch, n_q) if noisy else None
    picks, uniforms = pick.unbind(0), uniform.unbind(0)
    epss = eps.unbind(0) if eps is not None else None
    deltas = delta.unbind(0) if delta is not None else None
    for i in range(n):
        torch.randint(n_rows, (batch,), generator=gen, out=picks[i])
        torch.rand((2, batch), generator=gen, out=uniforms[i])
        if epss is not None:
            torch.randn((batch, latent), generator=gen, out=epss[i])
        if deltas is not None:
            torch.randn((batch, n_q), generator=gen, out=deltas[i])
    return pick, uniform, eps, delta


def minibatches(
    tensors: dict[str, torch.Tensor],
    draws: tuple[torch.Tensor, torch.Tensor, torch.Tensor | None, torch.Tensor | None],
    latent: int,
    history: bool,
    state_noise: float,
    correction_gain: float,
    earlier_prefix: float,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]:
    """Decoder inputs, targets and encoder inputs of the steps of ``draws`` (:func:`draw_steps`).

    Args:
        tensors: ``feats``, ``q``, ``a``, ``rows``, ``start`` and ``q_over_a`` as
            :func:`assist.recipe.fit_policy` prepares them.
        draws: The steps' draws.
        latent: Latent width (0: none).
        history: Without a latent, append the history summary to the state.
        state_noise: Scale of the state perturbation (normalized units).
        correction_gain: Gain of the corrective pull back [1/s].
        earlier_prefix: Chance that a sample's latent comes from an earlier prefix.

    Returns:
        ``x`` (n, batch, n_q + latent or history or 0), with the latent columns
        left to fill; ``target`` (n, batch, n_q); the encoder's input rows
        (n, batch, features), or None without a latent.
    """
    feats, q, a, rows = tensors["feats"], tensors["q"], tensors["a"], tensors["rows"]
    pick, uniform, eps, delta = draws
    n, batch = pick.shape
    n_q = q.shape[1]
    flat = pick.reshape(-1)
    k = rows.index_select(0, flat)
    q_in, target = q.index_select(0, k), a.index_select(0, k)
    if delta is not None:
        # Corrective labels: from a state pushed off the demonstration by delta, the
        # person's action plus a pull back towards it (gain [1/s], in physical units).
        d = delta.reshape(-1, n_q) * state_noise
        q_in = q_in + d
        target = target - correction_gain * d * tensors["q_over_a"]
    enc: torch.Tensor | None = None
    if eps is not None:
        # the latent comes from the history before k, or before an earlier step j
        s = tensors["start"].index_select(0, flat)
        earlier = uniform[:, 0].reshape(-1) < earlier_prefix
        frac = uniform[:, 1].reshape(-1)
        j = torch.where(earlier, s + (frac * (k - s + 1)).long(), k)
        enc = feats.index_select(0, j).view(n, batch, -1)
        x = torch.cat([q_in, torch.empty(len(flat), latent)], dim=1)
    elif history:
        x = torch.cat([q_in, feats.index_select(0, k)], dim=1)
    else:
        x = q_in.contiguous()
    return x.view(n, batch, -1), target.reshape(n, batch, n_q), enc
