"""The discriminator's inputs with in-place activations (assist/sari/training.py) vs the modules."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from support.assist_data import dataset

from assist.history import FEATURES, Normalizer
from assist.networks import MLP, Encoder
from assist.sari.training import discriminator_inputs, evaluate
from assist.steps import stack


@pytest.mark.parametrize("sizes", [[5, 3], [5, 8, 3], [11, 16, 16, 7]])
@pytest.mark.parametrize("dropout", [0.0, 0.3])
def test_evaluate_is_the_modules_forward_bit_for_bit(sizes: list[int], dropout: float) -> None:
    torch.manual_seed(1)
    mlp = MLP(sizes, dropout=dropout).eval()
    x = torch.randn(300, sizes[0])
    before = x.clone()
    with torch.no_grad():
        assert torch.equal(evaluate(mlp, x), mlp(x))
    assert torch.equal(x, before)  # the input is not touched


def test_evaluate_calls_a_network_training_with_dropout_as_it_is() -> None:
    torch.manual_seed(2)
    mlp = MLP([5, 8, 3], dropout=0.5).train()
    x = torch.randn(50, 5)
    torch.manual_seed(3)
    got = evaluate(mlp, x)
    torch.manual_seed(3)
    assert torch.equal(got, mlp(x))


def test_discriminator_inputs_are_the_module_formula_bit_for_bit() -> None:
    pairs = [(np.asarray(i.q), np.asarray(i.a_h)) for i in dataset(per_goal=2, seed=5)]
    norm = Normalizer.fit(
        np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs])
    )
    data = stack(norm, pairs)
    torch.manual_seed(4)
    encoder, decoder = Encoder(FEATURES, 4, 16).eval(), MLP([11, 24, 24, 7]).eval()
    rows = data.active
    feats = torch.as_tensor(data.features[rows], dtype=torch.float32)
    q = torch.as_tensor(data.q[rows], dtype=torch.float32)
    a = torch.as_tensor(data.a[rows], dtype=torch.float32)
    with torch.no_grad():
        mean, _ = encoder(feats)
        gap = a - decoder(torch.cat([q, mean], dim=1))
    want = torch.cat([feats, q, a, gap], dim=1)
    assert torch.equal(discriminator_inputs(encoder, decoder, data), want)
    bare = torch.cat([feats, q, a, torch.zeros_like(a)], dim=1)
    assert torch.equal(discriminator_inputs(encoder, decoder, data, residual=False), bare)
