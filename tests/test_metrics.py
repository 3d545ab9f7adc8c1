"""Trial metrics (analysis/metrics.py) against answers worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from analysis import (
    METRIC_COLUMNS,
    STEP_COLUMNS,
    AnalysisError,
    MetricsError,
    effort,
    reference_times,
    trial_metrics,
    vector_columns,
)

Q = list(vector_columns("q", 7))
Q_START = list(vector_columns("q_start", 7))
U_H = list(vector_columns("u_h", 3))
A_H = list(vector_columns("a_h", 7))
A_R = list(vector_columns("a_r", 7))


def _pad(v: tuple[float, ...]) -> list[float]:
    """A joint vector given by its first components, the rest zero."""
    return [*v, *([0.0] * (7 - len(v)))]


def _step(
    trial: int,
    t: float,
    u: tuple[float, float, float],
    q: tuple[float, ...],
    beta: float,
    a_h: tuple[float, ...],
    a_r: tuple[float, ...],
    status: int,
    ee: tuple[float, float, float],
) -> dict[str, object]:
    row: dict[str, object] = {"trial": trial, "t": t}
    row.update(zip(Q, _pad(q), strict=True))
    row.update(zip(U_H, u, strict=True))
    row["button"] = False
    row.update(zip(A_H, _pad(a_h), strict=True))
    row.update(zip(A_R, _pad(a_r), strict=True))
    row["beta"] = beta
    row.update(zip(vector_columns("a", 7), [0.0] * 7, strict=True))
    row.update(zip(vector_columns("a_safe", 7), [0.0] * 7, strict=True))
    row["filter_status"] = status
    row.update(zip(["ee_x", "ee_y", "ee_z"], ee, strict=True))
    row["progress"] = 0.0
    row["grasped"] = False
    return row


IDLE = (0.0, 0.0, 0.0)
FAR = (9.0, 9.0, 9.0)  # an end-effector position that only the last step must not have

# Trial 10 (dt 0.1 s, reference 0.4 s, q_start = 0, target (0.5, 0, 0.2)):
#  k  t    u_h           q (j0, j1)   beta  a_h    a_r     a_h.a_r  status
#  0  0.1  (1, 0, 0)     (0.3, 0.4)   0.0   (1,0)  (1,0)    +1       0
#  1  0.2  idle          (0.3, 0.4)   0.5   0      (1,0)    0        1
#  2  0.3  (0, .5, 0)    (0.9, 1.2)   0.5   (1,0)  (-1,0)   -1       1
#  3  0.4  idle          (0.9, 1.5)   1.0   0      (-1,0)   0        2
#  4  0.5  (0, 0, -.2)   (0.9, 2.0)   0.25  (0,1)  0        0        0
# input steps 0, 2, 4 -> input time 3 * 0.1 = 0.3 s; duration 0.5 s; effort 0.3/0.4 = 0.75
# |dq| = 0.5 (from q_start), 0, 1.0, 0.3, 0.5; weights 1, 0.5, 0.5, 0, 0.75
#   -> motion effort 0.5 + 0 + 0.5 + 0 + 0.375 = 1.375 rad (0.875 without q_start)
# last ee (0.8, 0.4, 0.2) vs target (0.5, 0, 0.2): (0.3, 0.4, 0) -> 0.5 m
# mean beta 2.25 / 5 = 0.45; conflicts among input steps: only k=2 (k=4 has a_r = 0) -> 1/3
# faults 1; clamped 2/5 = 0.4
TRIAL_10 = [
    _step(10, 0.1, (1.0, 0.0, 0.0), (0.3, 0.4), 0.0, (1.0,), (1.0,), 0, FAR),
    _step(10, 0.2, IDLE, (0.3, 0.4), 0.5, (), (1.0,), 1, FAR),
    _step(10, 0.3, (0.0, 0.5, 0.0), (0.9, 1.2), 0.5, (1.0,), (-1.0,), 1, FAR),
    _step(10, 0.4, IDLE, (0.9, 1.5), 1.0, (), (-1.0,), 2, FAR),
    _step(10, 0.5, (0.0, 0.0, -0.2), (0.9, 2.0), 0.25, (0.0, 1.0), (), 0, (0.8, 0.4, 0.2)),
]

# Trial 20 (dt 0.05 s, reference 0.4 s, no q_start, target (0, 0, 0)):
#  k  t     u_h             q (j0, j1)   beta  a_h    a_r        a_h.a_r  status
#  0  0.05  idle            (1.0, 0.0)   0.2   0      (1,0)      0        0
#  1  0.10  (.6, .8, 0)     (1.0, 0.2)   0.5   (1,1)  (-1, .5)   -0.5     0
#  2  0.15  (0, 0, .1)      (1.3, 0.6)   0.0   (1,1)  (-1, 2)    +1       2
#  3  0.20  idle            (1.3, 0.6)   0.9   0      0          0        2
# input steps 1, 2 -> 0.1 s; duration 0.2 s; effort 0.1/0.4 = 0.25
# |dq| = 0 (first step, no q_start), 0.2, 0.5, 0 -> 0.5*0.2 + 1*0.5 = 0.6 rad
# last ee (1, 2, 2) vs target 0 -> 3 m; mean beta 1.6 / 4 = 0.4
# conflicts: k=1 of the two input steps -> 0.5; faults 2; clamped 0
TRIAL_20 = [
    _step(20, 0.05, IDLE, (1.0, 0.0), 0.2, (), (1.0,), 0, FAR),
    _step(20, 0.10, (0.6, 0.8, 0.0), (1.0, 0.2), 0.5, (1.0, 1.0), (-1.0, 0.5), 0, FAR),
    _step(20, 0.15, (0.0, 0.0, 0.1), (1.3, 0.6), 0.0, (1.0, 1.0), (-1.0, 2.0), 2, FAR),
    _step(20, 0.20, IDLE, (1.3, 0.6), 0.9, (), (), 2, (1.0, 2.0, 2.0)),
]

EXPECTED = pd.DataFrame(
    {
        "input_time_s": [0.3, 0.1],
        "duration_s": [0.5, 0.2],
        "effort": [0.75, 0.25],
        "motion_effort": [1.375, 0.6],
        # both trials are shorter than one 0.5 s window and end before 2 s
        "authors_effort": [0.0, 0.0],
        "authors_command_effort": [0.0, 0.0],
        "final_error_m": [0.5, 3.0],
        "mean_beta": [0.45, 0.4],
        "conflict_fraction": [1 / 3, 0.5],
        "faults": [1, 2],
        "clamped_fraction": [0.4, 0.0],
        "success": [True, False],
    },
    index=pd.Index([10, 20], name="trial"),
)


def make_steps() -> pd.DataFrame:
    # trial 20 first: the result must still be sorted by trial
    return pd.DataFrame(TRIAL_20 + TRIAL_10, columns=list(STEP_COLUMNS))


def make_trials(q_start: bool = True) -> pd.DataFrame:
    trials = pd.DataFrame(
        {
            "trial": [20, 10],
            "dt": [0.05, 0.1],
            "reference_time_s": [0.4, 0.4],
            "target_x": [0.0, 0.5],
            "target_y": [0.0, 0.0],
            "target_z": [0.0, 0.2],
            "success": [False, True],
        }
    )
    if q_start:
        for c in Q_START:
            trials[c] = [np.nan, 0.0]  # trial 20 has no start configuration
    return trials


def test_step_columns_are_built_from_the_vector_prefixes() -> None:
    assert vector_columns("q", 3) == ("q_0", "q_1", "q_2")
    assert vector_columns("a_safe", 0) == ()
    assert len(STEP_COLUMNS) == 2 + 7 + 3 + 1 + 7 + 7 + 1 + 7 + 7 + 1 + 3 + 2
    assert STEP_COLUMNS[:3] == ("trial", "t", "q_0")
    assert STEP_COLUMNS[-2:] == ("progress", "grasped")
    assert STEP_COLUMNS.index("beta") == STEP_COLUMNS.index("a_r_6") + 1
    assert len(set(STEP_COLUMNS)) == len(STEP_COLUMNS)


def test_hand_computed_trials_give_every_metric() -> None:
    got = trial_metrics(make_steps(), make_trials())
    assert list(got.columns) == list(METRIC_COLUMNS)
    pd.testing.assert_frame_equal(got, EXPECTED, check_dtype=False, rtol=1e-12, atol=1e-12)
    assert got["faults"].dtype.kind == "i"
    assert got["success"].dtype == bool


def test_first_step_motion_counts_zero_without_q_start_columns() -> None:
    got = trial_metrics(make_steps(), make_trials(q_start=False))
    # trial 10 loses the 0.5 rad from q_start to its first step; trial 20 had none
    assert got.loc[10, "motion_effort"] == pytest.approx(0.875, abs=1e-12)
    assert got.loc[20, "motion_effort"] == pytest.approx(0.6, abs=1e-12)


@pytest.mark.parametrize(
    ("deadband", "input_time_s", "conflict_fraction"),
    [
        (0.0, 0.3, 1 / 3),  # |u_h| of trial 10: 1, 0, 0.5, 0, 0.2 -> steps 0, 2, 4
        (0.1, 0.3, 1 / 3),
        (0.3, 0.2, 1 / 2),  # 0.2 is below: steps 0, 2
        (0.5, 0.1, 0.0),  # strict: 0.5 is not above 0.5, only step 0 (no conflict)
        (1.0, 0.0, 0.0),  # no input step at all -> conflict fraction 0
    ],
)
def test_deadband_decides_which_small_inputs_count(
    deadband: float, input_time_s: float, conflict_fraction: float
) -> None:
    got = trial_metrics(make_steps(), make_trials(), deadband=deadband).loc[10]
    assert got["input_time_s"] == pytest.approx(input_time_s, abs=1e-12)
    assert got["effort"] == pytest.approx(input_time_s / 0.4, abs=1e-12)
    assert got["conflict_fraction"] == pytest.approx(conflict_fraction, abs=1e-12)


def test_shuffled_step_rows_give_identical_metrics() -> None:
    steps = make_steps()
    shuffled = steps.sample(frac=1.0, random_state=np.random.default_rng(3))
    assert not shuffled["t"].is_monotonic_increasing
    pd.testing.assert_frame_equal(
        trial_metrics(shuffled, make_trials()), trial_metrics(steps, make_trials())
    )


def test_missing_or_nonpositive_reference_gives_nan_effort() -> None:
    trials = make_trials()
    trials["reference_time_s"] = [0.0, np.nan]
    got = trial_metrics(make_steps(), trials)
    assert got["effort"].isna().all()
    assert got.loc[10, "input_time_s"] == pytest.approx(0.3)


def test_effort_is_elementwise_for_scalars_arrays_and_series() -> None:
    assert effort(3.0, 4.0) == pytest.approx(0.75)
    assert math.isnan(effort(3.0, 0.0))
    assert math.isnan(effort(3.0, -1.0))
    np.testing.assert_allclose(
        effort(np.array([1.0, 2.0, 3.0]), np.array([2.0, np.nan, 0.0])), [0.5, np.nan, np.nan]
    )
    # two Series are aligned on their index, not on position
    got = effort(pd.Series([1.0, 2.0], index=["a", "b"]), pd.Series([4.0, 1.0], index=["b", "a"]))
    assert isinstance(got, pd.Series)
    assert got["a"] == pytest.approx(1.0) and got["b"] == pytest.approx(0.5)


def _study_trials() -> pd.DataFrame:
    rows = [
        # participant, task, condition, duration [s], success -> expected reference [s]
        ("p1", "cup", "noassist", 10.0, True, 12.0),
        ("p1", "cup", "noassist", 14.0, True, 12.0),
        ("p1", "cup", "noassist", 60.0, False, 12.0),  # timed out: censored, not averaged
        ("p1", "cup", "sari", 8.0, True, 12.0),
        ("p1", "tape", "noassist", 20.0, True, 20.0),
        ("p1", "tape", "bayes", 5.0, False, 20.0),
        ("p2", "cup", "noassist", 30.0, True, 30.0),  # same task, other participant
        ("p2", "tape", "noassist", 60.0, False, np.nan),  # no successful baseline
        ("p2", "tape", "sari", 9.0, True, np.nan),
    ]
    cols = ["participant", "task", "condition", "duration_s", "success", "expected"]
    trials = pd.DataFrame(rows, columns=cols)
    trials.index = pd.Index([f"r{i}" for i in range(len(trials))][::-1])
    return trials


def test_reference_times_average_successful_baseline_trials_per_group() -> None:
    trials = _study_trials()
    got = reference_times(trials)
    assert got.name == "reference_time_s"
    assert list(got.index) == list(trials.index)
    np.testing.assert_allclose(got.to_numpy(), trials["expected"].to_numpy(), atol=1e-12)
    ratio = effort(pd.Series(6.0, index=trials.index), got)
    assert ratio["r5"] == pytest.approx(0.5)  # row 3: p1 cup sari, 6 s / 12 s
    assert ratio.isna().sum() == 2  # both p2 tape trials


def test_reference_times_follow_the_grouping_and_baseline_arguments() -> None:
    trials = _study_trials()
    # grouped by task only: cup baseline successes 10, 14, 30 -> 18; tape 20
    by_task = reference_times(trials, by="task")
    assert by_task["r0"] == pytest.approx(20.0)  # p2 tape sari
    assert by_task["r8"] == pytest.approx(18.0)
    # sari as the baseline: only p1 cup and p2 tape have a successful one
    as_sari = reference_times(trials, baseline="sari")
    assert as_sari["r8"] == pytest.approx(8.0) and as_sari["r0"] == pytest.approx(9.0)
    assert np.isnan(as_sari["r4"])  # p1 tape: no successful sari trial


def test_reference_times_without_any_baseline_are_all_nan() -> None:
    trials = _study_trials()
    trials["condition"] = "sari"
    assert reference_times(trials).isna().all()


def _drop(table: pd.DataFrame, column: str) -> pd.DataFrame:
    return table.drop(columns=[column])


@pytest.mark.parametrize(
    ("steps", "trials", "deadband", "match"),
    [
        (_drop(make_steps(), "beta"), make_trials(), 0.0, r"steps.*\['beta'\]"),
        (_drop(make_steps(), "u_h_2"), make_trials(), 0.0, "u_h_2"),
        (make_steps(), _drop(make_trials(), "target_y"), 0.0, "target_y"),
        (make_steps(), _drop(make_trials(), "q_start_3"), 0.0, "q_start_3"),
        (make_steps().iloc[:0], make_trials(), 0.0, "steps table is empty"),
        (make_steps(), make_trials().iloc[:0], 0.0, "trials table is empty"),
        (make_steps(), make_trials().iloc[[0]], 0.0, r"missing from the trials table: 10$"),
        (make_steps(), pd.concat([make_trials()] * 2), 0.0, "more than once: 10, 20"),
        (make_steps(), make_trials().assign(dt=[0.05, 0.0]), 0.0, "dt.*trials 10"),
        (pd.concat([make_steps(), make_steps().iloc[[0]]]), make_trials(), 0.0, "repeated.*20"),
        (make_steps().assign(t=np.nan), make_trials(), 0.0, "without a time"),
        (make_steps(), make_trials(), -0.1, "deadband"),
    ],
)
def test_bad_tables_raise_a_metrics_error_naming_the_problem(
    steps: pd.DataFrame, trials: pd.DataFrame, deadband: float, match: str
) -> None:
    with pytest.raises(MetricsError, match=match):
        trial_metrics(steps, trials, deadband=deadband)


def test_unknown_trials_are_listed_and_the_error_is_an_analysis_error() -> None:
    extra = pd.DataFrame(TRIAL_10)
    steps = pd.concat([make_steps(), extra.assign(trial=99), extra.assign(trial=7)])
    with pytest.raises(AnalysisError, match=r"trials table: 7, 99$"):
        trial_metrics(steps, make_trials())


def test_reference_times_name_missing_columns() -> None:
    with pytest.raises(MetricsError, match="condition"):
        reference_times(_study_trials().drop(columns=["condition"]))


# -- property test against a plain loop ---------------------------------------------------------


@st.composite
def recordings(draw: st.DrawFn) -> tuple[pd.DataFrame, pd.DataFrame]:
    n_trials = draw(st.integers(1, 3))
    rows: list[dict[str, object]] = []
    trial_rows: list[dict[str, object]] = []
    small = st.floats(-2.0, 2.0, allow_nan=False)
    for trial in range(n_trials):
        n = draw(st.integers(1, 8))
        dt = draw(st.sampled_from([0.01, 0.05, 0.1]))
        q = draw(hnp.arrays(float, (n, 7), elements=small))
        a_h = draw(hnp.arrays(float, (n, 7), elements=small))
        a_r = draw(hnp.arrays(float, (n, 7), elements=st.sampled_from([0.0]) | small))
        u = draw(hnp.arrays(float, (n, 3), elements=st.sampled_from([0.0]) | st.floats(-1, 1)))
        beta = draw(hnp.arrays(float, n, elements=st.floats(0.0, 1.0)))
        status = draw(hnp.arrays(int, n, elements=st.integers(0, 2)))
        for k in range(n):
            row: dict[str, object] = {"trial": trial, "t": dt * (k + 1), "beta": beta[k]}
            row.update(zip(Q, q[k], strict=True))
            row.update(zip(U_H, u[k], strict=True))
            row.update(zip(A_H, a_h[k], strict=True))
            row.update(zip(A_R, a_r[k], strict=True))
            row.update(filter_status=status[k], ee_x=0.0, ee_y=0.0, ee_z=0.0)
            rows.append(row)
        start = draw(st.none() | hnp.arrays(float, 7, elements=small))
        t_row: dict[str, object] = {"trial": trial, "dt": dt, "reference_time_s": 1.0}
        t_row.update(target_x=0.0, target_y=0.0, target_z=0.0, success=True)
        t_row.update(zip(Q_START, [np.nan] * 7 if start is None else start, strict=True))
        trial_rows.append(t_row)
    order = draw(st.permutations(range(len(rows))))
    return pd.DataFrame([rows[i] for i in order]), pd.DataFrame(trial_rows)


def _loop_oracle(steps: pd.DataFrame, trials: pd.DataFrame) -> dict[int, tuple[float, int, int]]:
    """Per trial: motion effort, input steps and conflict steps, one step at a time."""
    out = {}
    for _, info in trials.iterrows():
        rows = steps[steps["trial"] == info["trial"]].sort_values("t")
        prev = [info[c] for c in Q_START]
        if any(math.isnan(x) for x in prev):
            prev = list(rows.iloc[0][Q])
        motion, n_input, n_conflict = 0.0, 0, 0
        for _, row in rows.iterrows():
            q = list(row[Q])
            motion += (1.0 - row["beta"]) * math.sqrt(
                sum((a - b) ** 2 for a, b in zip(q, prev, strict=True))
            )
            prev = q
            if math.sqrt(sum(row[c] ** 2 for c in U_H)) > 0.0:
                n_input += 1
                if sum(row[h] * row[r] for h, r in zip(A_H, A_R, strict=True)) < 0.0:
                    n_conflict += 1
        out[int(info["trial"])] = (motion, n_input, n_conflict)
    return out


@settings(max_examples=100, deadline=None)
@given(recordings())
def test_random_recordings_satisfy_the_invariants_and_match_a_loop(
    data: tuple[pd.DataFrame, pd.DataFrame],
) -> None:
    steps, trials = data
    got = trial_metrics(steps, trials)
    assert (got["input_time_s"] >= 0.0).all()
    assert (got["input_time_s"] <= got["duration_s"] + 1e-12).all()
    assert got["conflict_fraction"].between(0.0, 1.0).all()
    assert (got["motion_effort"] >= 0.0).all()
    assert got["mean_beta"].between(0.0, 1.0).all()
    dt = trials.set_index("trial")["dt"]
    for trial, (motion, n_input, n_conflict) in _loop_oracle(steps, trials).items():
        assert got.loc[trial, "motion_effort"] == pytest.approx(motion, rel=1e-9, abs=1e-12)
        assert got.loc[trial, "input_time_s"] == pytest.approx(dt[trial] * n_input, abs=1e-12)
        expected = n_conflict / n_input if n_input else 0.0
        assert got.loc[trial, "conflict_fraction"] == pytest.approx(expected, abs=1e-12)


def test_authors_effort_samples_at_their_rate_and_weights_by_the_human_share() -> None:
    # dt 0.05 s: every 2nd step is one of their 0.1 s samples, j = 0..24 at steps 2j.
    # q_0 = 0.01 k at step k, so sample j is at 0.02 j: every 0.5 s window (5 samples)
    # moves 0.1 rad; 20 windows, beta 0.5 at both ends -> 20 * 0.5 * 0.1 = 1.0 rad.
    # a_h = (2, -1): |a_h|_1 = 3; samples at t = 0.05 (2j + 1) >= 2 s are j = 20..24,
    # so the command form is 5 * 0.5 * 3 = 7.5.
    rows = [
        _step(7, 0.05 * (k + 1), (1.0, 0.0, 0.0), (0.01 * k,), 0.5, (2.0, -1.0), (), 0, FAR)
        for k in range(50)
    ]
    trials = make_trials(q_start=False).iloc[:1].assign(trial=7, dt=0.05)
    got = trial_metrics(pd.DataFrame(rows, columns=list(STEP_COLUMNS)), trials)
    assert got.loc[7, "authors_effort"] == pytest.approx(1.0, abs=1e-12)
    assert got.loc[7, "authors_command_effort"] == pytest.approx(7.5, abs=1e-12)
