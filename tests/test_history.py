import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from assist.arbitration import Arbiter, ArbitrationConfig
from assist.errors import AssistError
from assist.history import FEATURES, History, Normalizer, batch_features
from assist.networks import auc


def _random(rng: np.random.Generator, T: int, idle_share: float) -> tuple[np.ndarray, np.ndarray]:
    q = np.cumsum(rng.normal(0, 0.02, (T, 7)), axis=0)
    a = rng.normal(0, 0.3, (T, 7))
    a[rng.random(T) < idle_share] = 0.0
    return q, a


@given(st.integers(2, 120), st.floats(0.0, 0.9), st.integers(0, 10_000))
@settings(max_examples=60, deadline=None)
def test_incremental_history_equals_the_batch_summary(T: int, idle: float, seed: int) -> None:
    rng = np.random.default_rng(seed)
    q, a = _random(rng, T, idle)
    norm = Normalizer.fit(q, a)
    batch = batch_features(norm, q, a)
    hist = History(norm)
    for k in range(T):
        np.testing.assert_allclose(hist.features, batch[k], atol=1e-12)
        hist.update(q[k], a[k])
    assert batch.shape == (T, FEATURES)


def test_idle_steps_leave_the_history_exactly_unchanged() -> None:
    rng = np.random.default_rng(1)
    q, a = _random(rng, 30, 0.0)
    hist = History(Normalizer.fit(q, a))
    for k in range(20):
        hist.update(q[k], a[k])
    before = hist.features.copy()
    for k in range(20, 30):
        assert not hist.update(q[k], np.zeros(7))  # the robot moves, the human does not push
    np.testing.assert_array_equal(hist.features, before)
    assert hist.count == 20


def test_normalizer_round_trips_and_rejects_malformed_data() -> None:
    rng = np.random.default_rng(2)
    q, a = _random(rng, 50, 0.2)
    norm = Normalizer.fit(q, a)
    again = Normalizer.from_dict(norm.to_dict())
    np.testing.assert_array_equal(again.q_scale, norm.q_scale)
    try:
        Normalizer.from_dict({"q_mean": [0.0] * 6, "q_scale": [1.0] * 7, "a_scale": [1.0] * 7})
    except AssistError as exc:
        assert "7 values" in str(exc)
    else:
        raise AssertionError("a 6-value mean was accepted")


@given(
    st.lists(st.tuples(st.floats(0, 1), st.booleans()), min_size=1, max_size=80),
    st.floats(0.1, 3.0),
    st.floats(0.0, 0.9),
    st.floats(0.0, 1.0),
    st.integers(0, 20),
    st.floats(0.0, 0.95),
)
@settings(max_examples=100, deadline=None)
def test_beta_stays_within_its_bounds_and_waits_for_the_warmup(
    stream: list[tuple[float, bool]],
    gain: float,
    offset: float,
    beta_max: float,
    warmup: int,
    smooth: float,
) -> None:
    arb = Arbiter(
        ArbitrationConfig(
            gain=gain, offset=offset, beta_max=beta_max, warmup=warmup, smoothing=smooth
        )
    )
    inputs = 0
    for conf, active in stream:
        inputs += active
        beta = arb.step(conf, active)
        assert 0.0 <= beta <= beta_max + 1e-12
        if inputs < warmup:
            assert beta == 0.0


def test_beta_follows_the_clipped_linear_rule_without_smoothing() -> None:
    arb = Arbiter(ArbitrationConfig(gain=2.0, offset=0.25, beta_max=0.8, warmup=0))
    assert arb.step(0.25, True) == 0.0
    assert arb.step(0.5, True) == 0.5
    assert arb.step(0.9, True) == 0.8  # clipped
    assert arb.step(float("nan"), True) == 0.0  # an undefined confidence takes no control


def test_auc_matches_the_pairwise_definition() -> None:
    rng = np.random.default_rng(3)
    pos, neg = rng.normal(1, 1, 40).round(1), rng.normal(0, 1, 30).round(1)  # rounding makes ties
    pairs = [(p > n) + 0.5 * (p == n) for p in pos for n in neg]
    assert auc(pos, neg) == np.mean(pairs)
    assert auc(np.array([1.0]), np.array([0.0])) == 1.0


def _gate_reference(cosines: list[float | None], window: int, zero: float, full: float) -> float:
    """The gate after a stream of (active) cosines, written out from its definition."""
    mean = 1.0
    for c in cosines:
        if c is not None:
            mean = mean + (max(-1.0, min(1.0, c)) - mean) / window
    return min(1.0, max(0.0, (mean - zero) / (full - zero)))


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.one_of(st.none(), st.floats(-1.5, 1.5, allow_nan=False)), min_size=1, max_size=80),
    st.floats(0.0, 1.0),
)
def test_the_agreement_gate_scales_the_paper_rule_by_the_mean_cosine(
    cosines: list[float | None], confidence: float
) -> None:
    config = ArbitrationConfig(
        warmup=0, agreement_window=20, agreement_zero=0.0, agreement_full=0.5
    )
    arb = Arbiter(config)
    for c in cosines:
        beta = arb.step(confidence, True, c)
    gate = _gate_reference(cosines, 20, 0.0, 0.5)
    paper = min(0.9, max(0.0, 1.3 * (confidence - 0.3)))
    assert beta == pytest.approx(paper * gate, abs=1e-12)


def test_pushing_against_the_robot_returns_control_within_half_a_second() -> None:
    arb = Arbiter(ArbitrationConfig(warmup=0, agreement_window=25))  # the named gate setting
    for _ in range(50):  # a second of agreement at full confidence
        assert arb.step(1.0, True, 0.9) == pytest.approx(0.9)
    steps = 0
    while arb.step(1.0, True, -0.9) > 0.0:
        steps += 1
    assert steps * 0.02 <= 0.5
    # idle steps keep the gate where it is; agreeing again reopens it
    assert arb.step(1.0, False, None) == 0.0
    for _ in range(100):
        beta = arb.step(1.0, True, 0.9)
    assert beta == pytest.approx(0.9, abs=0.01)


def test_a_zero_window_is_the_paper_rule_alone() -> None:
    arb = Arbiter(ArbitrationConfig(warmup=0, agreement_window=0))
    for _ in range(100):
        beta = arb.step(1.0, True, -1.0)
    assert beta == pytest.approx(0.9)


@pytest.mark.parametrize(
    ("field", "value"),
    [("agreement_window", -1), ("agreement_zero", 0.6), ("agreement_full", 1.5)],
)
def test_agreement_settings_out_of_range_are_refused(field: str, value: float) -> None:
    with pytest.raises(AssistError, match="out of range"):
        ArbitrationConfig(**{field: value})


def _recursive_summary(norm: Normalizer, q: np.ndarray, a: np.ndarray) -> np.ndarray:
    """The summary by the step-by-step recursion (the form before the filter)."""
    from assist.history import DECAYS, N_JOINTS

    x = np.concatenate([norm.q(q), norm.a(a)], axis=-1)
    active = np.any(a != 0.0, axis=1)
    xa = np.tile(x[active], len(DECAYS))
    decay = np.repeat(np.array(DECAYS), 2 * N_JOINTS)
    state, filtered = np.zeros(xa.shape[1]), np.empty_like(xa)
    for j, row in enumerate(xa):
        state = decay * state + (1.0 - decay) * row
        filtered[j] = state
    after = np.concatenate([filtered, np.log1p(np.arange(1, len(xa) + 1))[:, None] / 5.0], 1)
    count_before = np.concatenate([[0], np.cumsum(active)[:-1]])
    out = np.zeros((len(q), FEATURES))
    out[count_before > 0] = after[count_before[count_before > 0] - 1]
    return out


@given(st.integers(1, 200), st.floats(0.0, 1.0), st.integers(0, 10_000))
@settings(max_examples=40, deadline=None)
def test_the_filtered_summary_is_the_recursion_bit_for_bit(T: int, idle: float, seed: int) -> None:
    # the paper's recorded fits must not move: the filter computes the same floats
    rng = np.random.default_rng(seed)
    q, a = _random(rng, T, idle)
    norm = Normalizer.fit(q, a if np.any(a) else a + 1.0)
    assert np.array_equal(batch_features(norm, q, a), _recursive_summary(norm, q, a))
