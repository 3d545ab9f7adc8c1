"""The participant sweep's session order and the paired course of two runs, by hand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from study.studies.participant_sweep import course_table, session_order


def test_the_session_order_follows_the_phases_then_the_trials() -> None:
    trials = pd.DataFrame(
        {
            "participant": ["S01"] * 4 + ["S02"] * 2,
            "phase": ["learn", "known_demos", "known", "known_demos", "revisit", "known_demos"],
            "trial": [0, 1, 0, 0, 0, 0],
        }
    )
    out = session_order(trials)
    s01 = out[out["participant"] == "S01"]
    assert list(zip(s01["phase"], s01["trial"], strict=True)) == [
        ("known_demos", 0), ("known_demos", 1), ("known", 0), ("learn", 0),
    ]  # fmt: skip
    assert list(s01["session_trial"]) == [1, 2, 3, 4]
    assert list(out[out["participant"] == "S02"]["session_trial"]) == [1, 2]


def test_the_course_is_the_geometric_mean_ratio_per_block_over_participants() -> None:
    ratios = {"S01": [1.0, 1.0, 1.1, 1.2], "S02": [1.0, 1.0, 1.3, 1.0]}
    rows = [
        {"participant": p, "session_trial": k + 1, "phase": "learn", "ratio": r}
        for p, rs in ratios.items()
        for k, r in enumerate(rs)
    ]
    table = course_table(pd.DataFrame(rows), width=2)
    assert list(table["trials"]) == ["1-2", "3-4"]
    assert table["ratio"].iloc[0] == pytest.approx(1.0)
    per = [np.mean(np.log([1.1, 1.2])), np.mean(np.log([1.3, 1.0]))]
    assert table["ratio"].iloc[1] == pytest.approx(math.exp(np.mean(per)))
    half = 12.706 * np.std(per, ddof=1) / math.sqrt(2)  # t(0.975, 1)
    assert table["high"].iloc[1] == pytest.approx(math.exp(np.mean(per) + half), rel=1e-3)
    assert list(table["participants"]) == [2, 2]


def test_round_effort_is_the_mean_of_participant_means_per_round_of_three() -> None:
    from study.studies.participant_sweep import round_effort

    rows = [
        {"participant": p, "phase": "learn", "condition": "sari", "repetition": k,
         "included": True, "effort": e}
        for p, base in (("S01", 0.9), ("S02", 0.7))
        for k in range(6)
        for e in [base - 0.1 * (k // 3)]
    ]  # fmt: skip
    rows.append(dict(rows[0], condition="noassist", effort=5.0))  # another condition: not counted
    out = round_effort(pd.DataFrame(rows))
    assert [r["condition"] for r in out] == ["sari round 1", "sari round 2"]
    assert out[0]["mean"] == pytest.approx(0.8) and out[1]["mean"] == pytest.approx(0.7)
    assert out[0]["sd"] == pytest.approx(np.std([0.9, 0.7], ddof=1)) and out[0]["n"] == 2
