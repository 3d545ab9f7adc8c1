"""The return probe's offset formula and path distance, against an ODE and brute force."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from study.experiments.return_probe import path_distance, settled_offset


@pytest.mark.parametrize(
    ("beta", "v_perp", "gain"),
    [(0.8, 0.2, 2.0), (0.5, 0.3, 2.0), (0.9, 0.05, 1.0), (0.2, 0.2, 4.0)],
)
def test_the_settled_offset_is_where_the_integrated_offset_ends(
    beta: float, v_perp: float, gain: float
) -> None:
    # d' = (1 - beta) v_perp - beta gain d, by explicit Euler at 1 ms for 20 time constants
    dt, d = 1e-3, 0.0
    for _ in range(int(20.0 / (beta * gain) / dt)):
        d += dt * ((1.0 - beta) * v_perp - beta * gain * d)
    assert settled_offset(beta, v_perp, gain) == pytest.approx(d, rel=1e-6)


def test_the_issues_example_and_the_cases_without_a_fixed_point() -> None:
    # 0.2 rad/s against beta 0.8 with a gain of 2 /s: 0.025 rad
    assert settled_offset(0.8, 0.2, 2.0) == pytest.approx(0.025)
    assert settled_offset(0.0, 0.2, 2.0) == float("inf")
    assert settled_offset(0.8, 0.2, 0.0) == float("inf")


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), dim=st.sampled_from([3, 7]))
def test_the_path_distance_is_the_brute_force_minimum(seed: int, dim: int) -> None:
    rng = np.random.default_rng(seed)
    paths = [
        np.cumsum(rng.normal(0, 0.1, (int(rng.integers(1, 8)), dim)), axis=0) for _ in range(3)
    ]
    points = rng.normal(0, 0.3, (20, dim))
    got, tangent = path_distance(points, paths)
    # oracle: every segment sampled at 2001 points, and every vertex
    dense = []
    for p in paths:
        dense.append(p)
        for a, b in zip(p[:-1], p[1:], strict=True):
            s = np.linspace(0.0, 1.0, 2001)[:, None]
            dense.append(a + s * (b - a))
    cloud = np.concatenate(dense)
    want = np.min(np.linalg.norm(points[:, None, :] - cloud[None], axis=2), axis=1)
    longest = max(
        (np.linalg.norm(np.diff(p, axis=0), axis=1).max() for p in paths if len(p) > 1), default=0.0
    )
    assert np.all(got <= want + 1e-12)
    assert np.all(want - got <= longest / 2000 + 1e-12)
    norms = np.linalg.norm(tangent, axis=1)
    assert np.all(np.isclose(norms, 1.0) | (norms == 0.0))
