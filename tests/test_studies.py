"""Studies of studies without running any: seeds, intervals, the smallest-n rule, the grid,
the results journal, the figures and the commands' argument errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure
from scipy.stats import binomtest
from support.smoke_run import write_study_run

from analysis.figures import FigureError, figure_png, power_curve_figure, verdict_map_figure
from analysis.power import (
    BinomialError,
    SimulatedPowerError,
    clopper_pearson_interval,
    first_settled,
    smallest_n,
    verdict_table,
    wilson_interval,
)
from study.cli import main
from study.errors import UsageError
from study.protocol import ProtocolError, condition_order, load_protocol
from study.run.seeds import seed_of
from study.studies import (
    STUDY_TAG,
    JournalError,
    ResultsJournal,
    expand_grid,
    new_plan,
    open_folder,
    split_values,
    study_seed,
)

SMOKE = Path(__file__).resolve().parents[1] / "protocols" / "smoke.yaml"


def _record(point: int, study: int, n: int, **verdicts: str) -> dict:
    return {"point": point, "study": study, "n": n, "seed": 1, "verdicts": verdicts}


# ---------------------------------------------------------------- seeds and nesting


def test_each_study_seed_comes_from_the_base_seed_and_the_study_index_only() -> None:
    seeds = [study_seed(7, k) for k in range(50)]
    assert seeds == [seed_of(7, STUDY_TAG, k) for k in range(50)]
    assert len(set(seeds)) == 50
    assert study_seed(8, 0) != study_seed(7, 0)


def test_every_grid_point_runs_the_same_study_seeds_and_max_n_participants() -> None:
    protocol = load_protocol(SMOKE)
    plan = new_plan(
        "sweep", protocol, ns=[5], studies=2, seed=3, points=expand_grid(["agree_cos=0.7,0.9"])
    )
    assert [plan.protocol_of(p).participants.count for p in range(2)] == [5, 5]
    assert plan.protocol_of(1).participants.simulated.agree_cos == 0.9
    assert plan.units() == [(0, 0), (0, 1), (1, 0), (1, 1)]


def test_a_participants_condition_order_does_not_depend_on_how_many_take_part() -> None:
    # the Latin-square row is the participant's index: a prefix of a run of 12 has the
    # orders of a run of n; with 3 conditions (6 rows) only n = 6, 12 are balanced
    phase = load_protocol(SMOKE).phase("revisit")
    orders = [tuple(condition_order(phase, i, True)) for i in range(12)]
    assert orders[:6] == orders[6:]
    first_four = pd.Series([o[0] for o in orders[:4]]).value_counts()
    assert sorted(first_four) == [1, 1, 2]  # 4 participants: not every condition first equally


# ---------------------------------------------------------------- binomial intervals


@pytest.mark.parametrize("n", [1, 2, 5, 10, 17, 40])
@pytest.mark.parametrize("level", [0.95, 0.9])
def test_the_intervals_match_scipys_binomtest(n: int, level: float) -> None:
    for k in range(n + 1):
        ci = binomtest(k, n).proportion_ci(confidence_level=level, method="wilson")
        assert wilson_interval(k, n, level) == pytest.approx((ci.low, ci.high), abs=1e-12)
        ci = binomtest(k, n).proportion_ci(confidence_level=level, method="exact")
        assert clopper_pearson_interval(k, n, level) == pytest.approx((ci.low, ci.high), abs=1e-9)


@pytest.mark.parametrize(
    ("k", "n", "level"), [(3, 0, 0.95), (-1, 5, 0.95), (6, 5, 0.95), (1, 5, 1.0)]
)
def test_an_interval_of_impossible_counts_is_refused(k: int, n: int, level: float) -> None:
    with pytest.raises(BinomialError):
        wilson_interval(k, n, level)


# ---------------------------------------------------------------- table and smallest n


@pytest.mark.parametrize(
    ("values", "expected"),
    [
        ([0.5, 0.85, 0.9], 6),
        ([0.8, 0.8, 0.8], 4),  # reaching the target exactly counts
        ([0.85, 0.7, 0.9], 8),  # a dip: the curve settles only at the last n
        ([0.9, 0.9, 0.7], None),  # the largest n falls short
        ([0.1, 0.2, 0.3], None),
    ],
)
def test_the_smallest_n_is_where_the_curve_stays_at_the_target(values, expected) -> None:
    assert first_settled([4, 6, 8], values, 0.8) == expected


def test_the_verdict_table_counts_every_verdict_and_only_supported_as_power() -> None:
    verdicts = ["supported"] * 8 + ["not supported", "not evaluable"]
    records = [_record(0, k, 6, H1=v, Likert="not evidence") for k, v in enumerate(verdicts)]
    records += [_record(0, k, 4, H1="not evaluable", Likert="not evidence") for k in range(10)]
    table = verdict_table(records)
    row = table[(table["n"] == 6) & (table["hypothesis"] == "H1")].iloc[0]
    assert (row["supported"], row["not_supported"], row["not_evaluable"]) == (8, 1, 1)
    assert row["p_supported"] == 0.8
    assert (row["ci_low"], row["ci_high"]) == pytest.approx(wilson_interval(8, 10))
    assert list(table["hypothesis"]) == ["H1", "Likert", "H1", "Likert"]
    needs = smallest_n(table, 0.8).set_index("hypothesis")
    assert needs.loc["H1", "n_target"] == 6
    assert needs.loc["H1", "n_target_low"] is None  # [0.49, 0.94] does not reach 0.8
    assert needs.loc["Likert", "n_target"] is None


def test_a_study_recorded_twice_or_an_unknown_verdict_is_refused() -> None:
    with pytest.raises(SimulatedPowerError, match="recorded twice"):
        verdict_table([_record(0, 1, 4, H1="supported")] * 2)
    with pytest.raises(SimulatedPowerError, match="unknown verdict 'yes'"):
        verdict_table([_record(0, 1, 4, H1="yes")])


# ---------------------------------------------------------------- the sweep's grid


def test_the_grid_is_the_product_of_the_varied_values_first_key_slowest() -> None:
    points = expand_grid(["agree_cos=0.7,0.9", "phases.learn.retrain_every=1,2"])
    assert points == [
        {"participants.simulated.agree_cos": 0.7, "phases.learn.retrain_every": 1},
        {"participants.simulated.agree_cos": 0.7, "phases.learn.retrain_every": 2},
        {"participants.simulated.agree_cos": 0.9, "phases.learn.retrain_every": 1},
        {"participants.simulated.agree_cos": 0.9, "phases.learn.retrain_every": 2},
    ]
    assert split_values("[direct],[direct, arc] ,0.5") == ["[direct]", "[direct, arc]", "0.5"]
    assert expand_grid(["style_pool=[direct],[direct,arc]"])[1] == {
        "participants.simulated.style_pool": ["direct", "arc"]
    }


@pytest.mark.parametrize(
    ("option", "error", "match"),
    [
        ("agree_cos", UsageError, "expected KEY=V1,V2"),
        ("agree_cos=0.7,0.7", UsageError, "given twice"),
        ("count=3,4", UsageError, "set by --n"),
        ("agree_cos=0.7,", UsageError, "an empty value"),
        ("participants.simulated.agre_cos=0.7", ProtocolError, "unknown key 'agre_cos'"),
        ("agree_cos=2", ProtocolError, "participants.simulated.agree_cos"),
        ("phases.lern.trials_per_task=2", ProtocolError, "phases.lern.trials_per_task"),
    ],
)
def test_a_bad_grid_point_is_one_error_naming_the_key(option, error, match) -> None:
    with pytest.raises(error, match=match):
        new_plan("sweep", load_protocol(SMOKE), ns=[3], studies=1, points=expand_grid([option]))


# ---------------------------------------------------------------- the results folder


def test_the_journal_keeps_whole_lines_sets_aside_a_cut_one_and_refuses_repeats(
    tmp_path: Path,
) -> None:
    journal = ResultsJournal(tmp_path)
    journal.append(_record(0, 0, 4, H1="supported"))
    with journal.path.open("ab") as handle:
        handle.write(b'{"point": 0, "study": 1, "n"')  # a write cut by a kill
    again = ResultsJournal(tmp_path)
    assert len(again.records) == 1 and "cut-off" in again.recovered
    again.append(_record(0, 1, 4, H1="not supported"))
    assert [r["study"] for r in ResultsJournal(tmp_path).records] == [0, 1]
    with pytest.raises(JournalError, match="journaled already"):
        again.append(_record(0, 1, 4, H1="supported"))
    lines = journal.path.read_text().splitlines()
    journal.path.write_text("\n".join([lines[0], lines[0], ""]))
    with pytest.raises(JournalError, match="already journaled on line 1"):
        ResultsJournal(tmp_path)
    journal.path.write_text("not json\n" + lines[0] + "\n")
    with pytest.raises(JournalError, match="line 1: not JSON"):
        ResultsJournal(tmp_path)


def test_a_results_folder_refuses_another_plan_naming_what_differs(tmp_path: Path) -> None:
    protocol = load_protocol(SMOKE)
    open_folder(tmp_path, new_plan("power", protocol, ns=[3, 4], studies=2, seed=1))
    open_folder(tmp_path, new_plan("power", protocol, ns=[3, 4], studies=2, seed=1))
    stored = json.loads((tmp_path / "plan.json").read_text())
    assert stored["ns"] == [3, 4] and stored["studies"] == 2
    with pytest.raises(UsageError, match="differs in: ns, studies"):
        open_folder(tmp_path, new_plan("power", protocol, ns=[3, 5], studies=3, seed=1))


# ---------------------------------------------------------------- figures


def _sweep_table(keys: int) -> pd.DataFrame:
    rng = np.random.default_rng(0)
    labels = {}
    records = []
    for point in range(2**keys):
        labels[point] = {f"k{j}": str((point >> j) & 1) for j in range(keys)}
        for study in range(5):
            h1 = "supported" if rng.random() < 0.5 else "not supported"
            records.append(_record(point, study, 6, H1=h1, Likert="not evidence"))
    return verdict_table(records, labels=labels)


def test_the_power_curve_draws_one_panel_per_hypothesis() -> None:
    records = [
        _record(0, k, n, H1="supported" if k < n else "not evaluable", H2="not supported")
        for k in range(10)
        for n in (4, 6, 8)
    ]
    fig = power_curve_figure(verdict_table(records), title="test")
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    assert fig.axes[0].get_title() == "H1: 80% power from n = 8"
    assert fig.axes[1].get_title() == "H2: 80% power: none up to n = 8"
    assert figure_png(fig)[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_verdict_map_draws_one_heat_map_per_hypothesis_over_two_keys() -> None:
    fig = verdict_map_figure(_sweep_table(2), ["k0", "k1"])
    heat = [ax for ax in fig.axes if ax.images]
    assert len(heat) == 2
    assert heat[0].images[0].get_array().shape == (2, 2)
    assert figure_png(fig)[:4] == b"\x89PNG"
    with pytest.raises(FigureError, match="1 or 2 varied keys, got 3"):
        verdict_map_figure(_sweep_table(3), ["k0", "k1", "k2"])


# ---------------------------------------------------------------- the commands


def test_power_needs_a_run_folder_or_a_protocol_to_simulate(capsys) -> None:
    assert main(["power"]) == 2
    assert "give a run folder, or --simulate PROTOCOL" in capsys.readouterr().err
    assert main(["power", "runs/x", "--simulate", str(SMOKE)]) == 2
    assert "not both" in capsys.readouterr().err


def test_power_of_a_recorded_run_still_answers_without_simulate(tmp_path, capsys) -> None:
    folder = write_study_run(tmp_path / "run", plan=True)
    assert main(["power", str(folder)]) == 0
    out = capsys.readouterr().out
    assert "plan sha256" in out and "H1: n required" in out


def test_a_sweep_over_an_unknown_key_fails_before_anything_runs(tmp_path, capsys) -> None:
    out = tmp_path / "sweep"
    code = main(["sweep", str(SMOKE), "--vary", "agre_cos=0.5", "--n", "3", "--out", str(out)])
    assert code == 2
    assert "unknown key 'agre_cos'" in capsys.readouterr().err
    assert not out.exists()
