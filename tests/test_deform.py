"""Trajectory deformations (assist/deform.py): oracles, invariants and errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from assist.deform import (
    DeformConfig,
    DeformError,
    deform_segment,
    deformed,
    deformed_onset,
    min_accel_shape,
    negatives_with_onset,
    redirected,
    time_warp,
)
from assist.errors import AssistError

DT = 0.02
LENGTHS = [3, 4, 5, 6, 7, 10, 25, 50, 101, 200]


def _accel_cost(h: np.ndarray) -> float:
    """Summed squared second difference of ``h`` padded with zeros on both sides."""
    return float(np.sum(np.diff(np.concatenate([[0.0], h, [0.0]]), n=2) ** 2))


def _centre(length: int) -> list[int]:
    """The centre waypoint, or the centre pair for an even length."""
    return sorted({(length - 1) // 2, length // 2})


def _kkt_shape(length: int) -> np.ndarray:
    """Min-accel bump by a direct KKT solve over all ``length`` waypoints.

    Variables: the whole profile h. Constraints: h[0] = h[-1] = 0 and the mean of
    the centre waypoint(s) equals 1. Objective: the zero-padded acceleration cost.
    """
    d = np.zeros((length, length + 2))  # second differences of the padded profile
    for k in range(length):
        d[k, k : k + 3] = (1.0, -2.0, 1.0)
    d = d[:, 1:-1]  # the padding is fixed at zero
    c = np.zeros((3, length))
    c[0, 0] = c[1, -1] = 1.0
    c[2, _centre(length)] = 1.0 / len(_centre(length))
    kkt = np.block([[2.0 * d.T @ d, c.T], [c, np.zeros((3, 3))]])
    rhs = np.concatenate([np.zeros(length), [0.0, 0.0, 1.0]])
    return np.linalg.solve(kkt, rhs)[:length]


def _interaction(
    t: int, seed: int, idle: tuple[int, int] | None = (5, 15)
) -> tuple[np.ndarray, np.ndarray]:
    """A smooth random interaction: q integrates a_h (idle rows keep q still)."""
    rng = np.random.default_rng(seed)
    k = np.arange(t)[:, None]
    a_h = 0.3 * np.sin(2 * np.pi * k / max(t, 2) * rng.uniform(0.5, 2, 7) + rng.uniform(0, 6, 7))
    if idle is not None:
        a_h[idle[0] : idle[1]] = 0.0
    q = np.vstack([rng.uniform(-1, 1, 7), np.zeros((t - 1, 7))])
    q[1:] = q[0] + DT * np.cumsum(a_h[:-1], axis=0)
    return q, a_h


# --- min_accel_shape -----------------------------------------------------------------------------


@pytest.mark.parametrize("length", LENGTHS)
def test_shape_is_symmetric_and_peaks_at_one_in_the_centre(length: int) -> None:
    s = min_accel_shape(length)
    assert s.shape == (length,)
    np.testing.assert_array_equal(s, s[::-1])
    assert s.max() == 1.0
    np.testing.assert_allclose(s[_centre(length)], 1.0, rtol=0, atol=1e-12)
    assert np.all(s[1:-1] > 0)


@pytest.mark.parametrize("length", LENGTHS)
def test_shape_equals_the_kkt_solution_of_the_constrained_quadratic_program(length: int) -> None:
    np.testing.assert_allclose(min_accel_shape(length), _kkt_shape(length), rtol=0, atol=1e-9)


def _normal_matrix(length: int) -> np.ndarray:
    """``A^T A`` of :func:`min_accel_shape`'s docstring: the padded fourth difference."""
    n = length - 2
    a = np.zeros((n + 2, n))
    for j in range(n):
        a[j : j + 3, j] = (1.0, -2.0, 1.0)
    return a.T @ a


def _dense_shape(length: int) -> np.ndarray:
    """The old dense O(length^3) solve of ``A^T A x = impulse`` (the oracle of the closed form)."""
    n = length - 2
    impulse = np.zeros(n)
    impulse[[(n - 1) // 2, n // 2]] = 1.0
    x = np.linalg.solve(_normal_matrix(length), impulse)
    x = 0.5 * (x + x[::-1])
    shape = np.zeros(n + 2)
    shape[1:-1] = x / x.max()
    return shape


def _exact_beam(length: int) -> list[int]:
    """Four times the closed-form profile in Python integers (no rounding at all)."""
    n_1 = length - 1
    s2x4 = 4 if n_1 % 2 == 0 else 1
    out = []
    for i in range(length):
        m = min(i, n_1 - i)
        out.append(m * (m + 1) * ((3 * n_1 * n_1 + 4 * n_1 + s2x4) - 4 * (n_1 + 1) * m))
    return out


def test_closed_form_solves_the_normal_equations_exactly_in_integers() -> None:
    # A^T A is the fourth difference of the profile padded by two zeros each side: it
    # must vanish everywhere but at the centre waypoint(s), equal and positive there.
    for length in range(3, 801):
        h = [0, *_exact_beam(length), 0]
        fourth = [
            h[k - 2] - 4 * h[k - 1] + 6 * h[k] - 4 * h[k + 1] + h[k + 2]
            for k in range(2, length)  # h[k] is waypoint k - 1: the free ones 1 .. length - 2
        ]
        n = length - 2
        hits = {j: v for j, v in enumerate(fourth) if v != 0}
        assert sorted(hits) == sorted({(n - 1) // 2, n // 2}), length
        assert len(set(hits.values())) == 1 and min(hits.values()) > 0, length


def test_closed_form_is_the_exact_profile_to_one_rounding() -> None:
    for length in range(3, 801):
        exact = _exact_beam(length)
        peak = exact[(length - 1) // 2]
        want = np.array([v / peak for v in exact])  # Python's correctly rounded int division
        np.testing.assert_array_equal(min_accel_shape(length), want)


def test_closed_form_equals_the_old_dense_solve() -> None:
    # The two exact-integer tests above are the oracle; this one only checks that the
    # closed form is what the old dense code computed, to that code's own accuracy. A
    # backward-stable LU solve has relative forward error of order cond(A^T A) * eps,
    # and which roundings it makes depends on the BLAS kernel the CPU selects (one AMD
    # EPYC kernel missed a fixed 1e-12 at 136 waypoints). So the tolerance is the
    # matrix's own bound, doubled for the division by the peak, not a number read off
    # one machine.
    eps = np.finfo(np.float64).eps
    for length in [*range(3, 161), *range(161, 801, 31), 800]:
        dense, closed = _dense_shape(length), min_accel_shape(length)
        tol = 2.0 * np.linalg.cond(_normal_matrix(length)) * eps
        np.testing.assert_allclose(closed, dense, rtol=0, atol=tol, err_msg=str(length))


@pytest.mark.parametrize("length", [5, 6, 9, 20, 61])
def test_shape_has_less_acceleration_than_other_bumps_with_the_same_peak_and_support(
    length: int,
) -> None:
    u = np.linspace(0.0, 1.0, length)
    others = {
        "triangle": 1.0 - np.abs(2.0 * u - 1.0),
        "half-sine": np.sin(np.pi * u),
        "cosine bell": 0.5 * (1.0 - np.cos(2.0 * np.pi * u)),
    }
    shape = min_accel_shape(length)
    best = _accel_cost(shape)
    for name, bump in others.items():
        bump = bump / bump.max()
        bump[[0, -1]] = 0.0  # sin(pi) is 1e-16, not 0
        if np.allclose(bump, shape, rtol=0, atol=1e-12):  # the triangle, for length 6
            assert best == pytest.approx(_accel_cost(bump), rel=1e-12), name
        else:
            assert best < _accel_cost(bump), name


@pytest.mark.parametrize("length", [5, 8, 30])
def test_shape_is_a_local_minimum_under_admissible_perturbations(length: int) -> None:
    rng = np.random.default_rng(length)
    s = min_accel_shape(length)
    fixed = [0, length - 1, *_centre(length)]
    for _ in range(50):
        p = rng.normal(size=length) * rng.uniform(1e-3, 1.0)
        p[fixed] = 0.0
        assert _accel_cost(s + p) > _accel_cost(s)


def test_shape_returned_is_a_private_copy() -> None:
    first = min_accel_shape(9)
    first[4] = 123.0
    assert min_accel_shape(9)[4] == 1.0


@pytest.mark.parametrize("length", [2, 1, 0, -3, 2.5, True])
def test_shape_rejects_lengths_below_three(length: object) -> None:
    with pytest.raises(DeformError, match="length must be an integer >= 3"):
        min_accel_shape(length)  # type: ignore[arg-type]


def test_deform_error_is_an_assist_error() -> None:
    assert issubclass(DeformError, AssistError)


# --- deform_segment ------------------------------------------------------------------------------


@pytest.mark.parametrize(("start", "length"), [(0, 3), (0, 40), (7, 20), (17, 23), (10, 4)])
def test_endpoints_are_fixed_and_the_inside_moves(start: int, length: int) -> None:
    q, _ = _interaction(40, seed=1)
    out = deform_segment(q, start, length, np.arange(1.0, 8.0), 0.3)
    moved = np.linalg.norm(out - q, axis=1)
    stop = start + length - 1  # last waypoint of the segment
    assert np.all(moved[: start + 1] == 0.0)
    assert np.all(moved[stop:] == 0.0)
    assert np.all(moved[start + 1 : stop] > 0.0)


@pytest.mark.parametrize("length", [11, 12])
def test_peak_displacement_equals_magnitude_along_the_unit_direction(length: int) -> None:
    q = np.zeros((30, 7))
    direction = np.array([3.0, -4.0, 0.0, 0.0, 12.0, 0.0, 0.0])  # norm 13
    out = deform_segment(q, 5, length, direction, 0.42)
    peak = out[5 + _centre(length)[0]]
    np.testing.assert_allclose(peak, 0.42 * direction / 13.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(out, axis=1).max(), 0.42, rtol=0, atol=1e-12)


def test_deform_segment_leaves_its_input_untouched() -> None:
    q, _ = _interaction(20, seed=2)
    before = q.copy()
    deform_segment(q, 2, 10, np.ones(7), 0.5)
    np.testing.assert_array_equal(q, before)


@pytest.mark.parametrize(
    ("q", "start", "length", "direction", "match"),
    [
        (np.zeros((20, 6)), 0, 5, np.ones(7), r"shape \(T, 7\)"),
        (np.zeros(7), 0, 5, np.ones(7), r"shape \(T, 7\)"),
        (np.zeros((20, 7)), 0, 5, np.zeros(7), "nonzero"),
        (np.zeros((20, 7)), 0, 5, np.ones(6), "nonzero"),
        (np.zeros((20, 7)), 16, 5, np.ones(7), "outside"),
        (np.zeros((20, 7)), -1, 5, np.ones(7), "outside"),
        (np.zeros((20, 7)), 0, 2, np.ones(7), ">= 3"),
    ],
)
def test_deform_segment_rejects_bad_inputs(
    q: np.ndarray, start: int, length: int, direction: np.ndarray, match: str
) -> None:
    with pytest.raises(DeformError, match=match):
        deform_segment(q, start, length, direction, 0.2)


# --- time_warp -----------------------------------------------------------------------------------


@pytest.mark.parametrize("factor", [0.5, 0.6, 0.77, 1.3, 1.6, 2.0, 3.0])
def test_time_warp_keeps_endpoints_and_has_about_t_over_factor_steps(factor: float) -> None:
    q, a_h = _interaction(101, seed=3)
    qw, aw = time_warp(q, a_h, factor)
    assert qw.shape == aw.shape == (qw.shape[0], 7)
    assert abs(len(qw) - len(q) / factor) <= 1.0
    np.testing.assert_array_equal(qw[0], q[0])
    np.testing.assert_array_equal(qw[-1], q[-1])


@pytest.mark.parametrize("factor", [0.5, 0.7, 1.0, 1.4, 2.0])
def test_time_warp_keeps_idle_rows_zero_and_active_rows_active(factor: float) -> None:
    q, a_h = _interaction(101, seed=4, idle=(20, 47))
    a_h[80:83] = 0.0
    qw, aw = time_warp(q, a_h, factor)
    nearest = np.rint(np.arange(len(qw)) * (len(q) - 1) / (len(qw) - 1)).astype(int)
    source_active = np.any(a_h != 0.0, axis=1)[nearest]
    assert np.all(aw[~source_active] == 0.0)
    assert np.all(np.any(aw[source_active] != 0.0, axis=1))


@pytest.mark.parametrize("factor", [0.5, 2.0, 4.0])
def test_time_warp_scales_active_commands_by_the_factor(factor: float) -> None:
    q = np.cumsum(np.ones((101, 7)), axis=0) * 0.01
    a_h = np.zeros((101, 7))
    a_h[20:60] = np.linspace(-0.7, 0.7, 7)  # constant while active
    _, aw = time_warp(q, a_h, factor)
    active = np.any(aw != 0.0, axis=1)
    assert active.sum() > 0
    np.testing.assert_allclose(aw[active], factor * a_h[20][None].repeat(active.sum(), 0), 1e-12)


@pytest.mark.parametrize("factor", [0.6, 1.3, 2.0])
def test_time_warp_scaled_commands_still_follow_the_resampled_path(factor: float) -> None:
    t = 101
    a_h = np.tile(np.linspace(0.1, 0.7, 7), (t, 1))  # constant velocity: q is linear in time
    q = np.arange(t)[:, None] * DT * a_h
    qw, aw = time_warp(q, a_h, factor)
    np.testing.assert_allclose(np.diff(qw, axis=0) / DT, aw[:-1], rtol=0, atol=1e-12)


def test_time_warp_by_one_is_the_identity() -> None:
    q, a_h = _interaction(57, seed=5)
    qw, aw = time_warp(q, a_h, 1.0)
    np.testing.assert_allclose(qw, q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(aw, a_h, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("q", "a_h", "factor", "match"),
    [
        (np.zeros((1, 7)), np.zeros((1, 7)), 1.0, "at least 2 steps"),
        (np.zeros((5, 7)), np.zeros((5, 7)), 0.0, "factor must be"),
        (np.zeros((5, 7)), np.zeros((5, 7)), float("nan"), "factor must be"),
        (np.zeros((5, 7)), np.zeros((4, 7)), 1.0, "a_h must have the shape of q"),
        (np.zeros((5, 3)), np.zeros((5, 3)), 1.0, r"shape \(T, 7\)"),
    ],
)
def test_time_warp_rejects_bad_inputs(
    q: np.ndarray, a_h: np.ndarray, factor: float, match: str
) -> None:
    with pytest.raises(DeformError, match=match):
        time_warp(q, a_h, factor)


# --- deformed / negatives ------------------------------------------------------------------------


def test_deformed_is_deterministic_for_a_seeded_generator() -> None:
    q, a_h = _interaction(120, seed=6)
    first = deformed(q, a_h, np.random.default_rng(42))
    again = deformed(q, a_h, np.random.default_rng(42))
    other = deformed(q, a_h, np.random.default_rng(43))
    for x, y in zip(first, again, strict=True):
        np.testing.assert_array_equal(x, y)
    assert first[0].shape != other[0].shape or not np.array_equal(first[0], other[0])


@pytest.mark.parametrize("seed", range(10))
def test_deformed_keeps_idle_rows_zero_and_leaves_inputs_untouched(seed: int) -> None:
    q, a_h = _interaction(90, seed=seed, idle=(0, 30))
    q.setflags(write=False)
    before = (q.copy(), a_h.copy())
    config = DeformConfig(p_warp=0.0, p_redirect=0.0, p_shift=0.0)
    _, aw = deformed(q, a_h, np.random.default_rng(seed), config)
    np.testing.assert_array_equal(q, before[0])
    np.testing.assert_array_equal(a_h, before[1])
    assert np.all(aw[:30] == 0.0)
    assert np.all(np.any(aw[30:] != 0.0, axis=1))


@pytest.mark.parametrize("seed", range(10))
def test_deformed_really_deforms_by_at_least_the_minimum_magnitude(seed: int) -> None:
    q, a_h = _interaction(80, seed=seed)
    config = DeformConfig(p_warp=0.0, p_redirect=0.0, p_shift=0.0)
    qd, _ = deformed(q, a_h, np.random.default_rng(seed), config)
    assert np.linalg.norm(qd - q, axis=1).max() >= config.magnitude[0] * (1 - 1e-9)


def test_deformed_segments_have_the_configured_length_and_random_placement() -> None:
    q, a_h = _interaction(100, seed=14)
    config = DeformConfig(segment=(0.3, 0.3), p_warp=0.0, p_redirect=0.0, p_shift=0.0)
    firsts = set()
    for seed in range(30):
        qd, _ = deformed(q, a_h, np.random.default_rng(seed), config)
        moved = np.flatnonzero(np.any(qd != q, axis=1))
        assert len(moved) == 30 - 2  # the segment's two boundary waypoints stay put
        firsts.add(int(moved[0]))
    assert len(firsts) > 10


@pytest.mark.parametrize("seed", range(10))
def test_deformed_commands_differ_exactly_by_the_deformation_velocity(seed: int) -> None:
    q, a_h = _interaction(75, seed=seed, idle=(10, 25))
    qd, ad = deformed(
        q,
        a_h,
        np.random.default_rng(seed),
        DeformConfig(noise=0.0, p_warp=0.0, p_redirect=0.0, p_shift=0.0),
    )
    velocity = np.vstack([np.diff(qd - q, axis=0) / DT, np.zeros((1, 7))])
    active = np.any(a_h != 0.0, axis=1)
    assert np.abs(velocity[active]).max() > 0.1  # the check below is not vacuous
    np.testing.assert_allclose(ad[active] - a_h[active], velocity[active], rtol=0, atol=1e-9)
    assert np.all(ad[~active] == 0.0)


def test_deformed_noise_has_the_configured_spread() -> None:
    q, a_h = _interaction(2000, seed=7, idle=None)
    plain = DeformConfig(noise=0.0, p_warp=0.0, p_redirect=0.0, p_shift=0.0)
    noisy = DeformConfig(noise=0.1, p_warp=0.0, p_redirect=0.0, p_shift=0.0)
    _, a0, onset = deformed_onset(q, a_h, np.random.default_rng(8), plain)
    _, a1, onset1 = deformed_onset(q, a_h, np.random.default_rng(8), noisy)
    assert onset == onset1 and onset < len(q) - 500
    # the noise starts at the onset: before it the example is the recording itself
    np.testing.assert_array_equal(a1[:onset], a_h[:onset])
    assert np.std(a1[onset:] - a0[onset:]) == pytest.approx(0.1, rel=0.05)


def test_the_onset_marks_the_first_step_that_differs() -> None:
    q, a_h = _interaction(120, seed=3)
    rng = np.random.default_rng(4)
    for _ in range(30):
        q2, a2, onset = deformed_onset(q, a_h, rng, DeformConfig(p_warp=0.0, p_shift=0.0))
        assert len(q2) == len(q)
        np.testing.assert_array_equal(q2[: onset + 1], q[: onset + 1])
        np.testing.assert_array_equal(a2[:onset], a_h[:onset])
        assert not np.array_equal(a2[onset:], a_h[onset:])
    _, _, warped = deformed_onset(q, a_h, rng, DeformConfig(p_warp=1.0))
    assert warped == 0


def test_deformed_warps_with_probability_p_warp() -> None:
    q, a_h = _interaction(100, seed=9)
    rng = np.random.default_rng(10)
    lengths = [
        len(deformed(q, a_h, rng, DeformConfig(p_warp=1.0, p_redirect=0.0, p_shift=0.0))[0])
        for _ in range(20)
    ]
    assert all(n != 100 for n in lengths) or len(set(lengths)) > 1
    never = [
        len(deformed(q, a_h, rng, DeformConfig(p_warp=0.0, p_redirect=0.0, p_shift=0.0))[0])
        for _ in range(20)
    ]
    assert set(never) == {100}


@st.composite
def _smooth_interactions(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, int]:
    t = draw(st.integers(min_value=10, max_value=200))
    seed = draw(st.integers(min_value=0, max_value=2**31))
    start = draw(st.integers(min_value=0, max_value=t))
    stop = draw(st.integers(min_value=start, max_value=t))
    q, a_h = _interaction(t, seed, idle=(start, stop))
    return q, a_h, seed


@settings(deadline=None, max_examples=50)
@given(_smooth_interactions())
def test_deformed_outputs_are_finite_trajectories(case: tuple[np.ndarray, np.ndarray, int]) -> None:
    q, a_h, seed = case
    qd, ad = deformed(q, a_h, np.random.default_rng(seed))
    assert qd.ndim == 2 and qd.shape[1] == 7 and len(qd) >= 2
    assert ad.shape == qd.shape
    assert np.all(np.isfinite(qd)) and np.all(np.isfinite(ad))
    if not np.any(a_h):
        assert not np.any(ad)


@pytest.mark.parametrize(
    ("q", "a_h", "dt", "match"),
    [
        (np.zeros((3, 7)), np.zeros((3, 7)), DT, "at least 4 steps"),
        (np.zeros((10, 7)), np.zeros((10, 6)), DT, "a_h must have the shape of q"),
        (np.zeros((10, 2, 7)), np.zeros((10, 2, 7)), DT, r"shape \(T, 7\)"),
        (np.full((10, 7), np.nan), np.zeros((10, 7)), DT, "q must be finite"),
        (np.zeros((10, 7)), np.zeros((10, 7)), 0.0, "dt must be"),
    ],
)
def test_deformed_rejects_bad_inputs(q: np.ndarray, a_h: np.ndarray, dt: float, match: str) -> None:
    with pytest.raises(DeformError, match=match):
        deformed(q, a_h, np.random.default_rng(0), dt=dt)


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("magnitude", (0.5, 0.1), "magnitude"),
        ("segment", (0.3, 1.5), "segment"),
        ("warp", (0.0, 1.0), "warp"),
        ("noise", -0.1, "noise"),
        ("p_warp", 1.5, "p_warp"),
    ],
)
def test_config_rejects_bad_ranges(field: str, value: object, match: str) -> None:
    with pytest.raises(DeformError, match=match):
        DeformConfig(**{field: value})  # type: ignore[arg-type]


def test_negatives_draws_n_examples_from_the_given_interactions() -> None:
    data = [_interaction(60, seed=11), _interaction(140, seed=12)]
    config = DeformConfig(p_warp=0.0, p_redirect=0.0, p_shift=0.0)
    out = negatives_with_onset(data, 30, np.random.default_rng(13), config)
    assert len(out) == 30
    assert {len(q) for q, _, _ in out} == {60, 140}
    assert all(0 <= onset < len(q) for q, _, onset in out)
    again = negatives_with_onset(data, 30, np.random.default_rng(13), config)
    for (q1, a1, k1), (q2, a2, k2) in zip(out, again, strict=True):
        np.testing.assert_array_equal(q1, q2)
        np.testing.assert_array_equal(a1, a2)
        assert k1 == k2
    assert negatives_with_onset(data, 0, np.random.default_rng(0)) == []


@pytest.mark.parametrize(
    ("data", "n", "match"),
    [([], 3, "no interactions"), ([(np.zeros((9, 7)), np.zeros((9, 7)))], -1, "n must be")],
)
def test_negatives_rejects_bad_requests(data: list, n: int, match: str) -> None:
    with pytest.raises(DeformError, match=match):
        negatives_with_onset(data, n, np.random.default_rng(0))


def test_redirected_keeps_the_prefix_and_speed_and_follows_the_new_direction() -> None:
    rng = np.random.default_rng(4)
    q = np.cumsum(rng.normal(0, 0.01, (60, 7)), axis=0)
    a_h = rng.normal(0, 0.3, (60, 7))
    a_h[[10, 30, 31]] = 0.0
    direction = np.arange(1.0, 8.0)
    q2, a2 = redirected(q, a_h, 20, direction)
    np.testing.assert_array_equal(q2[:21], q[:21])
    np.testing.assert_array_equal(a2[:20], a_h[:20])
    np.testing.assert_allclose(np.linalg.norm(a2, axis=1), np.linalg.norm(a_h, axis=1), atol=1e-12)
    unit = direction / np.linalg.norm(direction)
    active = np.any(a2[20:] != 0, axis=1)
    np.testing.assert_allclose(
        a2[20:][active] / np.linalg.norm(a2[20:][active], axis=1)[:, None],
        unit[None].repeat(active.sum(), 0),
        atol=1e-12,
    )
    assert np.all(a2[30] == 0) and np.all(a2[31] == 0)
    np.testing.assert_allclose(q2[21:], q2[20:-1] + 0.02 * a2[20:-1], atol=1e-12)
    with pytest.raises(DeformError, match="switch"):
        redirected(q, a_h, 60, direction)
    with pytest.raises(DeformError, match="direction"):
        redirected(q, a_h, 5, np.zeros(7))


@pytest.mark.parametrize("switch", [0, 1, 17, 58, 59])
def test_redirected_positions_are_the_step_by_step_recursion_bit_for_bit(switch: int) -> None:
    rng = np.random.default_rng(switch)
    q = np.cumsum(rng.normal(0, 0.01, (60, 7)), axis=0)
    a_h = rng.normal(0, 0.3, (60, 7))
    a_h[[10, 30, 31]] = 0.0
    q2, a2 = redirected(q, a_h, switch, rng.normal(size=7), dt=0.013)
    want = q.copy()
    for k in range(switch, len(q) - 1):
        want[k + 1] = want[k] + 0.013 * a2[k]
    np.testing.assert_array_equal(q2, want)


def test_deformed_redirects_with_the_configured_probability() -> None:
    rng = np.random.default_rng(8)
    q = np.cumsum(rng.normal(0, 0.01, (80, 7)), axis=0)
    a_h = rng.normal(0, 0.3, (80, 7))
    config = DeformConfig(p_warp=0.0, p_redirect=1.0, p_shift=0.0, noise=0.0)
    _, a2 = deformed(q, a_h, np.random.default_rng(1), config)
    norms = np.linalg.norm(a2, axis=1)
    np.testing.assert_allclose(norms, np.linalg.norm(a_h, axis=1), atol=1e-12)  # speed kept
    directions = a2[-10:] / norms[-10:, None]
    np.testing.assert_allclose(
        directions, directions[:1].repeat(10, 0), atol=1e-12
    )  # one new heading


def test_a_shifted_interaction_is_offset_rigidly_from_the_first_step() -> None:
    q, a_h = _interaction(80, seed=12)
    config = DeformConfig(p_warp=0.0, p_redirect=0.0, p_shift=1.0, noise=0.0)
    q2, a2, onset = deformed_onset(q, a_h, np.random.default_rng(2), config)
    offset = q2 - q
    assert onset == 0
    np.testing.assert_allclose(offset, offset[:1].repeat(len(q), 0), atol=1e-12)
    assert config.magnitude[0] <= np.linalg.norm(offset[0]) <= 3 * config.magnitude[1]
    np.testing.assert_array_equal(a2, a_h)
