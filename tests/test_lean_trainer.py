"""The lean gradient step: gradients against autograd and finite differences, Adam, fits."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from support.assist_data import dataset
from torch import nn

from assist.dagger import DAgger, DaggerConfig
from assist.errors import AssistError
from assist.lean import FlatAdam, LeanMLP
from assist.networks import MLP
from assist.recipe import annealed, schedule
from assist.sari import SariAssistant, SariConfig


@pytest.fixture(scope="module")
def data() -> list:
    return dataset(per_goal=2, seed=0)


def _net(seed: int) -> MLP:
    torch.manual_seed(seed)
    return MLP([5, 6, 6, 3])


def _loss(mlp: MLP, x: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    return ((mlp(x) - target) ** 2).sum(dim=1).mean()


def test_the_hand_written_gradient_is_autograds_and_finite_differences() -> None:
    with torch.random.fork_rng():
        first = _net(0)
        x = torch.randn(9, 5)
        target = torch.randn(9, 3)
    lean = LeanMLP([first])
    with torch.no_grad():
        y, inputs = lean.forward(0, x)
        d_x = lean.backward(0, inputs, 2.0 * (y - target) / len(x), need_input=True)
    xa = x.clone().requires_grad_(True)
    loss = _loss(first, xa, target)
    loss.backward()
    auto = torch.cat(
        [
            torch.cat([p.grad.ravel() for p in lin.parameters()])
            for lin in first.net
            if isinstance(lin, nn.Linear)
        ]
    )
    assert torch.allclose(lean.grad, auto, rtol=1e-5, atol=1e-6)
    assert d_x is not None and torch.allclose(d_x, xa.grad, rtol=1e-5, atol=1e-6)
    # central finite differences of the loss in float64, on a few parameters
    flat = lean.flat.double()
    w = [
        p.detach().double()
        for lin in first.net
        if isinstance(lin, nn.Linear)
        for p in (lin.weight, lin.bias)
    ]
    sizes = [t.numel() for t in w]

    def loss_at(vec: torch.Tensor) -> float:
        parts = list(torch.split(vec, sizes))
        h = x.double()
        for i in range(0, len(parts), 2):
            wi = parts[i].view(w[i].shape)
            h = h @ wi.t() + parts[i + 1]
            if i < len(parts) - 2:
                h = torch.tanh(h)
        return float(((h - target.double()) ** 2).sum(dim=1).mean())

    for idx in (0, 7, 31, 45, len(flat) - 1):
        e = torch.zeros_like(flat)
        e[idx] = 1e-6
        fd = (loss_at(flat + e) - loss_at(flat - e)) / 2e-6
        assert fd == pytest.approx(float(lean.grad[idx]), rel=1e-3, abs=1e-6)


def test_flat_adam_is_torch_adam_on_a_toy_problem() -> None:
    gen = torch.Generator().manual_seed(3)
    p_ref = [torch.randn(4, 3, generator=gen), torch.randn(3, generator=gen)]
    flat = torch.cat([p.ravel() for p in p_ref]).clone()
    grad = torch.zeros_like(flat)
    params = [p.clone().requires_grad_(True) for p in p_ref]
    opt = torch.optim.Adam(params, lr=0.01)
    sched = annealed(opt, 50, 0.05)
    ours = FlatAdam(flat, grad)
    rates = schedule(0.01, 50, 0.05)
    for t in range(50):
        g = [torch.randn(p.shape, generator=gen) for p in params]
        for p, gi in zip(params, g, strict=True):
            p.grad = gi.clone()
        grad.copy_(torch.cat([gi.ravel() for gi in g]))
        opt.step()
        sched.step()
        ours.step(rates[t])
        ref = torch.cat([p.detach().ravel() for p in params])
        assert torch.allclose(flat, ref, rtol=1e-6, atol=1e-7)


def _weights(model: SariAssistant) -> torch.Tensor:
    nets = (model.encoder, model.decoder, model.discriminator)
    return torch.cat([p.detach().ravel() for net in nets for p in net.parameters()])


def _fit(data: list, trainer: str, steps: int = 40) -> tuple[SariAssistant, object]:
    cfg = SariConfig(steps=steps, disc_steps=30, warm_steps=10, recipe={"trainer": trainer}, seed=2)
    model = SariAssistant(cfg)
    return model, model.fit(data)


def test_a_lean_fit_follows_the_autograd_fit_to_float_rounding(data: list) -> None:
    # the same draws in the same order: after a few steps the weights differ by rounding only
    auto, r_auto = _fit(data, "autograd", steps=5)
    lean, r_lean = _fit(data, "lean", steps=5)
    wa, wl = _weights(auto), _weights(lean)
    assert torch.allclose(wa, wl, rtol=1e-3, atol=1e-4)
    assert r_lean.losses[-1] == pytest.approx(r_auto.losses[-1], rel=1e-4)


def test_the_same_seed_gives_the_same_lean_weights(data: list) -> None:
    a, _ = _fit(data, "lean")
    b, _ = _fit(data, "lean")
    assert torch.equal(_weights(a), _weights(b))


def test_dagger_takes_the_lean_step_too(data: list) -> None:
    fits = []
    for trainer in ("autograd", "lean"):
        model = DAgger(DaggerConfig(steps=5, recipe={"trainer": trainer}, seed=1))
        model.fit(data)
        fits.append(torch.cat([p.detach().ravel() for p in model.policy.parameters()]))
    assert torch.allclose(fits[0], fits[1], rtol=1e-3, atol=1e-4)


def test_an_unknown_trainer_is_refused() -> None:
    with pytest.raises(AssistError, match="unknown trainer 'fast'.*autograd, lean"):
        SariConfig(steps=5, recipe={"trainer": "fast"})
    with pytest.raises(AssistError, match="unknown trainer 'fast'"):
        DaggerConfig(recipe={"trainer": "fast"})


def test_the_lean_step_leaves_the_global_rng_alone(data: list) -> None:
    before = torch.random.get_rng_state()
    _fit(data, "lean", steps=5)
    assert torch.equal(before, torch.random.get_rng_state())
    assert np.isfinite(_weights(_fit(data, "lean", steps=5)[0]).numpy()).all()


@pytest.mark.parametrize(("steps", "final"), [(1, 0.05), (7, 0.05), (1500, 0.05), (300, 1.0)])
def test_the_schedule_is_the_schedulers_rates_bit_for_bit(steps: int, final: float) -> None:
    dummy = torch.zeros(1, requires_grad=True)
    opt = torch.optim.SGD([dummy], lr=3e-3)
    sched = annealed(opt, steps, final)
    rates = []
    for _ in range(steps):
        rates.append(opt.param_groups[0]["lr"])
        opt.step()
        sched.step()
    assert schedule(3e-3, steps, final) == rates
