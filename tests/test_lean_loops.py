"""The batched lean loops against golden arrays of the step-by-step loops they replaced.

tests/data/lean_loops_golden.npz holds the inputs (stacked training tensors,
each network's initial weights, the discriminator's samples) and what the old
loops (one draw, one gather, one ``float`` per step) returned: drawing a chunk
of steps' random numbers first and gathering their minibatches at once must not
change a single value: same weights, same losses, same generator state
afterwards, for every kind of policy input. The goldens were made with the
torch of ``torch_version`` in the file, on CPU, with one thread (as each worker
of a study trains); the tests train with one thread too, since the order of a
multi-threaded sum changes the last bits.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from torch.nn.utils import vector_to_parameters

from assist.lean import discriminator_loop
from assist.networks import MLP, Encoder
from assist.recipe import Recipe, policy_loop, schedule

GOLDEN = Path(__file__).parent / "data" / "lean_loops_golden.npz"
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


@pytest.fixture(autouse=True)
def one_thread() -> Iterator[None]:
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def golden() -> dict[str, np.ndarray]:
    with np.load(GOLDEN) as data:
        return dict(data)


@pytest.fixture(scope="module")
def tensors(golden: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
    names = ("feats", "q", "a", "rows", "start", "q_over_a")
    return {k: torch.from_numpy(golden[f"in_{k}"].copy()) for k in names}


def _nets(kind: str, n_features: int, init: np.ndarray | None = None) -> tuple[MLP | None, MLP]:
    torch.manual_seed(4)
    if kind == "latent":
        nets: tuple[MLP | None, MLP] = Encoder(n_features, 4, 16).mlp, MLP([7 + 4, 24, 24, 7])
    else:
        width = 7 + (n_features if kind == "history" else 0)
        nets = None, MLP([width, 24, 24, 7])
    if init is not None:
        params = [p for n in nets if n is not None for p in n.parameters()]
        with torch.no_grad():
            vector_to_parameters(torch.from_numpy(init.copy()), params)
    return nets


def _weights(*nets: MLP | None) -> torch.Tensor:
    return torch.cat([p.detach().ravel() for n in nets if n is not None for p in n.parameters()])


@pytest.mark.parametrize(
    ("kind", "state_noise", "steps"),
    [("latent", 0.15, 230), ("latent", 0.0, 100), ("state", 0.15, 130), ("history", 0.15, 7)],
)
def test_the_batched_policy_loop_is_the_step_by_step_loop_bit_for_bit(
    golden: dict[str, np.ndarray],
    tensors: dict[str, torch.Tensor],
    kind: str,
    state_noise: float,
    steps: int,
) -> None:
    tag = f"{kind}_{state_noise:g}_{steps}"
    encoder, decoder = _nets(kind, tensors["feats"].shape[1], golden[f"{tag}_init"])
    gen = torch.Generator().manual_seed(11)
    with torch.no_grad():
        losses = policy_loop(
            encoder,
            decoder,
            tensors,
            replace(RECIPE, state_noise=state_noise),
            steps,
            gen,
            kind == "history",
        )
    assert losses == golden[f"{tag}_losses"].tolist()
    assert len(losses) == (steps - 1) // 100 + 1
    assert np.array_equal(_weights(encoder, decoder).numpy(), golden[f"{tag}_weights"])
    assert np.array_equal(gen.get_state().numpy(), golden[f"{tag}_gen"])  # as many draws


@pytest.mark.parametrize("steps", [1, 100, 257])
def test_the_batched_discriminator_loop_is_the_step_by_step_loop(
    golden: dict[str, np.ndarray], steps: int
) -> None:
    xp, xn = (torch.from_numpy(golden[k].copy()) for k in ("disc_xp", "disc_xn"))
    disc = MLP([9, 16, 16, 1])
    with torch.no_grad():
        vector_to_parameters(
            torch.from_numpy(golden[f"disc_{steps}_init"].copy()), list(disc.parameters())
        )
    g = torch.Generator().manual_seed(7)
    with torch.no_grad():
        loss = discriminator_loop(disc, xp, xn, 32, schedule(3e-3, steps, 0.05), g)
    assert np.array_equal(_weights(disc).numpy(), golden[f"disc_{steps}_weights"])
    assert np.array_equal(g.get_state().numpy(), golden[f"disc_{steps}_gen"])
    # the loss is reduced per step in one call after the loop instead of one call a step
    assert loss == pytest.approx(float(golden[f"disc_{steps}_loss"]), rel=1e-6)


def test_an_empty_loop_trains_nothing(tensors: dict[str, torch.Tensor]) -> None:
    encoder, decoder = _nets("latent", tensors["feats"].shape[1])
    before = _weights(encoder, decoder)
    with torch.no_grad():
        assert policy_loop(encoder, decoder, tensors, RECIPE, 0, torch.Generator(), False) == []
        assert (
            discriminator_loop(decoder, tensors["q"], tensors["q"], 8, [], torch.Generator()) == 0.0
        )
    assert torch.equal(_weights(encoder, decoder), before)
