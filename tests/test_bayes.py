import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from assist.bayes import Bayes, BayesConfig
from assist.data import Interaction
from assist.errors import AssistError

# A plausible arm posture; the 2-D examples move joints 0 and 1 only.
BASE = np.array([0.0, 0.2, 0.0, -1.8, 0.0, 2.0, 0.8])
ZERO = np.zeros(7)


def at(x: float, y: float) -> np.ndarray:
    """BASE shifted by (x, y) [rad] in joints 0 and 1."""
    q = BASE.copy()
    q[0] += x
    q[1] += y
    return q


def two_goals(**overrides: object) -> Bayes:
    kw: dict = dict(
        rationality=2.0, speed=0.3, gain=2.0, warmup=0, beta_max=0.8, confidence_full=0.9
    )
    kw.update(overrides)
    return Bayes([at(1, 0), at(0, 1)], ["right", "up"], BayesConfig(**kw))


def straight(a: np.ndarray, b: np.ndarray, n: int) -> list[np.ndarray]:
    """n + 1 configurations from a to b, evenly spaced."""
    return [a + (b - a) * k / n for k in range(n + 1)]


def test_posterior_beta_and_action_match_the_hand_computed_two_goal_example() -> None:
    bayes = two_goals()
    for q in straight(at(0, 0), at(0.5, 0), 5):
        a_r, beta = bayes.act(q, ZERO)
    # Path cost C = 0.5 (five steps of 0.1). Cost-to-go now: V_right = 0.5,
    # V_up = sqrt(0.5^2 + 1^2) = sqrt(1.25); from the start both were V(q0) = 1.
    # With lam = 2 and a uniform prior:
    #   log P(right) = -2 (0.5 + 0.5)        + 2 * 1 + log 0.5 - log Z = 0 + log 0.5 - log Z
    #   log P(up)    = -2 (0.5 + sqrt(1.25)) + 2 * 1 + log 0.5 - log Z = 1 - 2 sqrt(1.25) + ...
    # so P(right) = 1 / (1 + exp(1 - 2 sqrt(1.25))) = 1 / (1 + exp(-1.2360679...)).
    assert bayes.path_cost == pytest.approx(0.5, abs=1e-12)
    p_right = 1.0 / (1.0 + math.exp(1.0 - 2.0 * math.sqrt(1.25)))
    np.testing.assert_allclose(bayes.posterior, [p_right, 1.0 - p_right], rtol=0, atol=1e-12)
    assert p_right == pytest.approx(0.774879, abs=1e-6)
    assert bayes.most_likely == "right"
    # beta: c0 = 1/G = 0.5, slope = beta_max / (0.9 - 0.5) = 0.8 / 0.4 = 2.
    assert beta == pytest.approx(2.0 * (p_right - 0.5), abs=1e-12)
    # a_R: 0.5 rad from "right", far enough that speed (0.3 < gain * 0.5 = 1) sets its length.
    expected = np.zeros(7)
    expected[0] = 0.3
    np.testing.assert_allclose(a_r, expected, rtol=0, atol=1e-12)


def test_action_slows_down_proportionally_near_the_goal() -> None:
    bayes = two_goals()
    bayes.act(at(0, 0), ZERO)
    a_r, _ = bayes.act(at(0.95, 0), ZERO)
    # 0.05 rad away: gain * 0.05 = 0.1 rad/s < speed = 0.3 rad/s
    assert a_r[0] == pytest.approx(2.0 * 0.05, abs=1e-12)
    assert np.count_nonzero(a_r) == 1
    a_r, _ = bayes.act(at(1, 0), ZERO)
    np.testing.assert_array_equal(a_r, ZERO)


def test_moving_straight_to_a_goal_raises_its_posterior_monotonically() -> None:
    bayes = two_goals()
    p = []
    for q in straight(at(0, 0), at(1, 0), 20):
        bayes.act(q, ZERO)
        p.append(bayes.posterior[0])
    assert p[0] == pytest.approx(0.5, abs=1e-12)
    assert np.all(np.diff(p) > 0)
    assert p[-1] > 0.85


def test_moving_to_the_midpoint_between_symmetric_goals_stays_undecided() -> None:
    bayes = two_goals()
    for q in straight(at(0, 0), at(0.5, 0.5), 20):
        _, beta = bayes.act(q, ZERO)
        np.testing.assert_allclose(bayes.posterior, [0.5, 0.5], atol=1e-9)
        assert beta == pytest.approx(0.0, abs=1e-8)


def test_moving_away_from_a_goal_lowers_its_posterior() -> None:
    bayes = two_goals()
    bayes.act(at(0, 0), ZERO)
    bayes.act(at(0, -0.3), ZERO)  # away from "up", sideways to "right"
    assert bayes.posterior[1] < 0.5
    assert bayes.most_likely == "right"


def _drive(bayes: Bayes | None, start: np.ndarray, target: np.ndarray, n: int) -> dict:
    """A human who always steers to ``target`` at 0.4 rad/s; blended as in the trial loop."""
    dt, q = 0.02, start.copy()
    log: dict = {"beta": [], "dot": [], "p_notepad": []}
    for _ in range(n):
        d = target - q
        dist = float(np.linalg.norm(d))
        a_h = 0.4 * d / dist * min(1.0, dist / 0.05) if dist > 0 else ZERO
        if bayes is None:
            a = a_h
        else:
            a_r, beta = bayes.act(q, a_h)
            a = beta * a_r + (1.0 - beta) * a_h
            log["beta"].append(beta)
            log["dot"].append(float(a_h @ a_r))
            log["p_notepad"].append(bayes.posterior[0])
            log["a"] = a
        q = q + dt * a
    log["q"] = q
    return log


def test_an_unknown_goal_beside_a_known_one_ends_in_a_deadlock() -> None:
    # The appendix failure in miniature: the robot knows the notepad and the tape;
    # the human wants the drawer, which lies past the notepad's side.
    notepad, tape, drawer = at(0.8, 0.1), at(-0.5, 0.7), at(1.1, -0.5)
    start = at(0, 0)
    alone = _drive(None, start, drawer, 400)
    assert np.linalg.norm(alone["q"] - drawer) < 1e-3  # the human alone gets there

    joint = BayesConfig(rationality=5.0, speed=0.5, beta_max=0.8, confidence_full=0.9, warmup=10)
    bayes = Bayes([notepad, tape], ["notepad", "tape"], joint)
    log = _drive(bayes, start, drawer, 400)
    # The early motion is also towards the notepad, so the robot becomes sure of it ...
    assert bayes.most_likely == "notepad"
    assert log["p_notepad"][-1] > 0.99
    assert np.all(np.diff(log["p_notepad"][:100]) > -1e-12)
    # ... arbitration rises to its maximum and stays there ...
    assert log["beta"][:10] == [0.0] * 10
    assert log["beta"][-1] == pytest.approx(bayes.config.beta_max, abs=1e-12)
    # ... helpful while the directions agree, then the robot pushes against the human
    assert log["dot"][20] > 0
    assert all(d < 0 for d in log["dot"][-100:])
    # and the arm stalls by the notepad, well short of the drawer.
    assert np.linalg.norm(log["q"] - notepad) < 0.1
    assert np.linalg.norm(log["q"] - drawer) > 0.5
    assert np.linalg.norm(log["a"]) < 1e-3


def test_beta_is_zero_during_warmup_and_reset_starts_a_new_trial() -> None:
    bayes = two_goals(warmup=3)
    path = straight(at(0, 0), at(0.6, 0), 6)
    betas = [bayes.act(q, ZERO)[1] for q in path]
    assert betas[:3] == [0.0, 0.0, 0.0]
    assert betas[3] > 0
    first_posterior = bayes.posterior

    bayes.reset()
    assert bayes.path_cost == 0.0 and bayes.steps == 0
    np.testing.assert_array_equal(bayes.posterior, [0.5, 0.5])
    # the first configuration after reset is the new start: no evidence yet
    _, beta = bayes.act(at(0.6, 0), ZERO)
    assert beta == 0.0 and bayes.path_cost == 0.0
    np.testing.assert_array_equal(bayes.posterior, [0.5, 0.5])
    # and the same trial again gives the same answers
    bayes.reset()
    assert [bayes.act(q, ZERO)[1] for q in path] == betas
    np.testing.assert_array_equal(bayes.posterior, first_posterior)


def test_the_posterior_follows_the_state_even_on_idle_steps() -> None:
    # The robot's own motion counts as evidence (standard formulation, see module doc).
    bayes = two_goals()
    bayes.act(at(0, 0), ZERO)
    bayes.act(at(0.2, 0), ZERO)
    assert bayes.posterior[0] > 0.5
    assert bayes.path_cost == pytest.approx(0.2, abs=1e-12)


def test_a_prior_shifts_the_posterior_before_any_motion() -> None:
    bayes = two_goals(prior=(3.0, 1.0))
    np.testing.assert_allclose(bayes.posterior, [0.75, 0.25], atol=1e-12)
    bayes.act(at(0, 0), ZERO)
    np.testing.assert_allclose(bayes.posterior, [0.75, 0.25], atol=1e-12)
    assert bayes.most_likely == "right"


def test_fit_learns_nothing_and_reports_the_count() -> None:
    bayes = two_goals()
    before = bayes.metadata()
    data = [Interaction(np.zeros((3, 7)), np.zeros((3, 7)))] * 4
    report = bayes.fit(data)
    assert report.interactions == 4 and report.losses == ()
    assert bayes.metadata() == before


def test_save_and_load_round_trip_gives_identical_actions(tmp_path: Path) -> None:
    bayes = two_goals(prior=(2.0, 1.0), warmup=2)
    path = bayes.save(tmp_path / "sub" / "bayes.json")
    meta = json.loads(path.read_text())
    assert meta["kind"] == "bayes" and meta["goal_names"] == ["right", "up"]
    assert np.array(meta["goals"]).shape == (2, 7)
    assert meta["config"]["rationality"] == 2.0

    loaded = Bayes.load(path)
    assert loaded.config == bayes.config and loaded.goal_names == bayes.goal_names
    rng = np.random.default_rng(7)
    q = at(0, 0)
    for _ in range(30):
        q = q + rng.normal(0, 0.05, 7)
        a1, b1 = bayes.act(q, ZERO)
        a2, b2 = loaded.act(q, ZERO)
        np.testing.assert_array_equal(a1, a2)
        assert b1 == b2


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ('{"kind": "noassist"}', "'noassist' assistant, not 'bayes'"),
        ("{not json", "cannot read"),
        ("[1, 2]", "JSON object"),
        ('{"kind": "bayes", "goals": []}', "missing"),
        ('{"kind": "bayes", "goals": [], "goal_names": [], "config": {}}', r"shape \(G, 7\)"),
        (
            '{"kind": "bayes", "goals": [[0,0,0,0,0,0,0]], "goal_names": ["a"],'
            ' "config": {"confidence_zero": 0.2, "colour": 1}}',
            "bad config",
        ),
    ],
)
def test_loading_a_wrong_or_corrupt_file_raises(tmp_path: Path, text: str, match: str) -> None:
    path = tmp_path / "x.json"
    path.write_text(text)
    with pytest.raises(AssistError, match=match):
        Bayes.load(path)


def test_loading_a_missing_file_raises(tmp_path: Path) -> None:
    with pytest.raises(AssistError, match="cannot read"):
        Bayes.load(tmp_path / "nope.json")


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("rationality", 0.0),
        ("rationality", float("nan")),
        ("speed", -1.0),
        ("gain", float("inf")),
        ("beta_max", 1.5),
        ("confidence_full", 0.0),
        ("confidence_full", "high"),
        ("warmup", -1),
        ("warmup", 2.5),
        ("prior", (1.0, 0.0)),
        ("prior", "ab"),
        ("confidence_zero", 1.0),
        ("confidence_zero", 0.95),  # not below confidence_full
    ],
)
def test_config_validation_names_the_field(field: str, value: object) -> None:
    with pytest.raises(AssistError, match=f"BayesConfig.{field}"):
        BayesConfig(**{field: value})  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("goals", "names", "config", "match"),
    [
        (np.zeros((2, 6)), ["a", "b"], None, r"shape \(G, 7\).*\(2, 6\)"),
        (np.zeros(7), ["a"], None, r"shape \(G, 7\)"),
        (np.zeros((0, 7)), [], None, "G >= 1"),
        (np.full((2, 7), np.nan), ["a", "b"], None, "finite"),
        (np.zeros((2, 7)), ["a"], None, "2 goals but 1 names"),
        (np.zeros((2, 7)), ["a", "a"], None, "distinct"),
        (np.zeros((2, 7)), ["a", "b"], BayesConfig(prior=(1.0,)), "BayesConfig.prior"),
        (np.zeros((1, 7)), ["a"], None, "BayesConfig.confidence_full"),
        (np.zeros((4, 7)), list("abcd"), BayesConfig(confidence_full=0.2), "confidence_full"),
    ],
)
def test_bad_goals_or_names_are_rejected(
    goals: np.ndarray, names: list[str], config: BayesConfig | None, match: str
) -> None:
    with pytest.raises(AssistError, match=match):
        Bayes(goals, names, config)


def test_a_single_goal_works_with_an_explicit_confidence_zero() -> None:
    config = BayesConfig(warmup=0, confidence_zero=0.0, beta_max=0.8)
    bayes = Bayes([at(1, 0)], ["only"], config)
    _, beta = bayes.act(at(0, 0), ZERO)
    assert beta == pytest.approx(0.8) and bayes.most_likely == "only"


@pytest.mark.parametrize(("q", "a_h"), [(np.zeros(6), ZERO), (ZERO, np.full(7, np.inf))])
def test_act_rejects_malformed_inputs(q: np.ndarray, a_h: np.ndarray) -> None:
    with pytest.raises(AssistError, match="Bayes.act"):
        two_goals().act(q, a_h)


@settings(max_examples=100, deadline=None)
@given(
    n_goals=st.integers(2, 5),
    seed=st.integers(0, 2**32 - 1),
    rationality=st.floats(0.01, 200.0),
    speed=st.floats(0.01, 2.0),
    gain=st.floats(0.01, 20.0),
    beta_max=st.floats(0.0, 1.0),
    warmup=st.integers(0, 5),
    step=st.floats(1e-6, 1.0),
)
def test_posterior_beta_and_action_stay_in_range(
    n_goals: int,
    seed: int,
    rationality: float,
    speed: float,
    gain: float,
    beta_max: float,
    warmup: int,
    step: float,
) -> None:
    rng = np.random.default_rng(seed)
    goals = rng.uniform(-3, 3, (n_goals, 7))
    config = BayesConfig(rationality, speed, gain, beta_max, 0.95, warmup)
    bayes = Bayes(goals, [f"g{i}" for i in range(n_goals)], config)
    q = rng.uniform(-3, 3, 7)
    for k in range(15):
        if k == 7:
            q = goals[0].copy()  # exactly on a goal: a zero-length action
        a_r, beta = bayes.act(q, rng.normal(0, 1, 7))
        p = bayes.posterior
        assert p.shape == (n_goals,) and np.all(p >= 0)
        assert abs(p.sum() - 1.0) <= 1e-12
        assert 0.0 <= beta <= beta_max
        assert np.all(np.isfinite(a_r))
        assert np.linalg.norm(a_r) <= speed * (1 + 1e-12)
        q = q + rng.normal(0, step, 7)


class _PointArm:
    """A known-truth kinematics: the hand is q[:3] [m], joints 0-2 move it one to one."""

    def position(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(q[:3], dtype=float)

    def velocity(self, q: np.ndarray, a: np.ndarray) -> np.ndarray:
        return np.asarray(a[:3], dtype=float)

    def to_joint(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.concatenate([np.asarray(v, dtype=float), np.zeros(4)])


EE_GOALS = np.array([[0.3, 0.0, 0.0], [0.0, 0.3, 0.0]])


def test_end_effector_bayes_scores_the_commanded_progress_towards_each_goal() -> None:
    cfg = BayesConfig(rationality=40.0, warmup=0)
    bayes = Bayes(EE_GOALS, ["a", "b"], cfg, _PointArm())
    q = np.zeros(7)
    u = np.array([0.1, 0.05, 0.0, 0, 0, 0, 0])  # towards a mostly
    bayes.act(q, u)
    # oracle: log-odds = lam * dt * (u . heading_a - u . heading_b)
    expected = 40.0 * 0.02 * (0.1 - 0.05)
    post = bayes.posterior
    assert np.log(post[0] / post[1]) == pytest.approx(expected, rel=1e-9)
    a_r, _ = bayes.act(q, np.zeros(7))
    np.testing.assert_allclose(a_r[:3], [cfg.speed, 0.0, 0.0], atol=1e-12)


def test_end_effector_bayes_is_not_convinced_by_its_own_motion() -> None:
    bayes = Bayes(EE_GOALS, ["a", "b"], BayesConfig(warmup=0), _PointArm())
    q = np.zeros(7)
    for _ in range(50):  # the robot moves towards b; the human is idle
        q = q + 0.02 * np.array([0.0, 0.15, 0, 0, 0, 0, 0])
        bayes.act(q, np.zeros(7))
    np.testing.assert_allclose(bayes.posterior, [0.5, 0.5])
    state = Bayes(EE_GOALS, ["a", "b"], BayesConfig(warmup=0, evidence="state"), _PointArm())
    q = np.zeros(7)
    for _ in range(50):
        q = q + 0.02 * np.array([0.0, 0.15, 0, 0, 0, 0, 0])
        state.act(q, np.zeros(7))
    assert state.most_likely == "b"  # the state variant counts the robot's motion


def test_end_effector_goals_must_be_points_and_evidence_known() -> None:
    with pytest.raises(AssistError, match=r"shape \(G, 3\)"):
        Bayes(np.zeros((2, 7)), ["a", "b"], None, _PointArm())
    with pytest.raises(AssistError, match="evidence must be one of command, state"):
        BayesConfig(evidence="joint")
