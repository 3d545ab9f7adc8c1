"""The batched lean loops against the step-by-step ones they replace (tests/support/old_loops.py).

Drawing a chunk of steps' random numbers first and gathering their minibatches
at once must not change a single value: same weights, same losses, same
generator state afterwards, for every kind of policy input.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch
from support.assist_data import dataset
from support.old_loops import old_discriminator_loop, old_policy_loop

from assist.history import Normalizer
from assist.lean import discriminator_loop
from assist.networks import MLP, Encoder
from assist.recipe import Recipe, policy_loop, schedule
from assist.steps import stack

RECIPE = Recipe(
    batch=32,
    lr=3e-3,
    lr_final=0.05,
    state_noise=0.15,
    correction_gain=2.0,
    kl_weight=1.65e-3,
    earlier_prefix=0.563,
    trainer="lean",
)


@pytest.fixture(scope="module")
def tensors() -> dict[str, torch.Tensor]:
    pairs = [(np.asarray(i.q), np.asarray(i.a_h)) for i in dataset(per_goal=2, seed=0)]
    norm = Normalizer.fit(
        np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs])
    )
    data = stack(norm, pairs)
    rows = np.flatnonzero(data.active)
    return {
        "feats": torch.as_tensor(data.features, dtype=torch.float32),
        "q": torch.as_tensor(data.q, dtype=torch.float32),
        "a": torch.as_tensor(data.a, dtype=torch.float32),
        "rows": torch.as_tensor(rows),
        "start": torch.as_tensor(data.start[rows]),
        "q_over_a": torch.as_tensor(norm.q_scale / norm.a_scale, dtype=torch.float32),
    }


def _nets(kind: str, n_features: int) -> tuple[MLP | None, MLP]:
    torch.manual_seed(4)
    if kind == "latent":
        return Encoder(n_features, 4, 16).mlp, MLP([7 + 4, 24, 24, 7])
    width = 7 + (n_features if kind == "history" else 0)
    return None, MLP([width, 24, 24, 7])


def _weights(*nets: MLP | None) -> torch.Tensor:
    return torch.cat([p.detach().ravel() for n in nets if n is not None for p in n.parameters()])


@pytest.mark.parametrize(
    ("kind", "state_noise", "steps"),
    [("latent", 0.15, 230), ("latent", 0.0, 100), ("state", 0.15, 130), ("history", 0.15, 7)],
)
def test_the_batched_policy_loop_is_the_step_by_step_loop_bit_for_bit(
    tensors: dict[str, torch.Tensor], kind: str, state_noise: float, steps: int
) -> None:
    recipe = replace(RECIPE, state_noise=state_noise)
    runs = []
    for loop in (old_policy_loop, policy_loop):
        encoder, decoder = _nets(kind, tensors["feats"].shape[1])
        gen = torch.Generator().manual_seed(11)
        with torch.no_grad():
            losses = loop(encoder, decoder, tensors, recipe, steps, gen, kind == "history")
        runs.append((losses, _weights(encoder, decoder), gen.get_state()))
    (old_losses, old_w, old_state), (new_losses, new_w, new_state) = runs
    assert new_losses == old_losses
    assert len(new_losses) == (steps - 1) // 100 + 1
    assert torch.equal(new_w, old_w)
    assert torch.equal(new_state, old_state)  # the same number of draws


@pytest.mark.parametrize("steps", [1, 100, 257])
def test_the_batched_discriminator_loop_is_the_step_by_step_loop(steps: int) -> None:
    gen = torch.Generator().manual_seed(2)
    xp, xn = torch.randn(300, 9, generator=gen) + 0.5, torch.randn(500, 9, generator=gen)
    rates = schedule(3e-3, steps, 0.05)
    runs = []
    for loop in (old_discriminator_loop, discriminator_loop):
        torch.manual_seed(5)
        disc = MLP([9, 16, 16, 1])
        g = torch.Generator().manual_seed(7)
        with torch.no_grad():
            loss = loop(disc, xp, xn, 32, rates, g)
        runs.append((loss, _weights(disc), g.get_state()))
    (old_loss, old_w, old_state), (new_loss, new_w, new_state) = runs
    assert torch.equal(new_w, old_w)
    assert torch.equal(new_state, old_state)
    # the loss is reduced per step in one call after the loop instead of one call a step
    assert new_loss == pytest.approx(old_loss, rel=1e-6)


def test_an_empty_loop_trains_nothing(tensors: dict[str, torch.Tensor]) -> None:
    encoder, decoder = _nets("latent", tensors["feats"].shape[1])
    before = _weights(encoder, decoder)
    with torch.no_grad():
        assert policy_loop(encoder, decoder, tensors, RECIPE, 0, torch.Generator(), False) == []
        assert (
            discriminator_loop(decoder, tensors["q"], tensors["q"], 8, [], torch.Generator()) == 0.0
        )
    assert torch.equal(_weights(encoder, decoder), before)
