"""Power studies sized by their precision: the stopping rule and its resumable rounds."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pandas as pd
import pytest
from scipy import stats
from support.fake_studies import fake_study, fake_verdicts
from support.studies_writer import tiny_studies_protocol

from analysis.power.precision import half_width, round_ends, stopping
from study.cli import main
from study.studies import JOURNAL, execute, new_plan, render_text, study_seed, summarize
from study.studies.plan import StudiesPlan

SMOKE = Path(__file__).resolve().parents[1] / "protocols" / "smoke.yaml"


def _wilson_half(k: int, n: int) -> float:
    """Half the Wilson 95 % interval's width, by hand (clipped to [0, 1] at k = 0 and k = n)."""
    z = stats.norm.ppf(0.975)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    low = 0.0 if k == 0 else centre - half
    high = 1.0 if k == n else centre + half
    return (high - low) / 2


@pytest.mark.parametrize(("k", "n"), [(5, 10), (0, 16), (16, 16), (30, 96), (48, 96), (7, 13)])
def test_the_half_width_is_half_the_wilson_interval(k: int, n: int) -> None:
    assert half_width(k, n) == pytest.approx(_wilson_half(k, n), abs=1e-12)


def test_the_half_width_of_5_of_10_is_the_textbook_interval() -> None:
    assert half_width(5, 10) == pytest.approx((0.7634 - 0.2366) / 2, abs=1e-4)


def _records(verdicts: list[str], n: int = 4, point: int = 0) -> list[dict]:
    return [
        {"point": point, "study": k, "n": n, "seed": k, "verdicts": {"H1": v}}
        for k, v in enumerate(verdicts)
    ]


def test_a_cell_always_supported_stops_where_the_hand_computation_says() -> None:
    # k = n: low = n / (n + z^2), so half-width z^2 / (2 (n + z^2)) <= 0.1 iff n >= 4 z^2 = 15.37
    z2 = stats.norm.ppf(0.975) ** 2
    first = math.ceil(4 * z2)
    assert first == 16
    records = _records(["supported"] * 40)
    (stop,) = stopping(records, [(0, 4)], precision=0.1, batch=1, cap=40).values()
    assert (stop.studies, stop.reason) == (16, "precision")
    assert stop.widest == pytest.approx(z2 / (2 * (16 + z2)))
    # in rounds of 10 it is judged at 10 (0.139 > 0.1) and stops at 20
    (stop,) = stopping(records, [(0, 4)], precision=0.1, batch=10, cap=40).values()
    assert (stop.studies, stop.reason) == (20, "precision")
    assert stop.widest == pytest.approx(_wilson_half(20, 20))


def test_a_cell_near_one_half_runs_to_the_cap_and_says_so() -> None:
    records = _records(["supported", "not supported"] * 30)
    (stop,) = stopping(records, [(0, 4)], precision=0.1, batch=10, cap=55).values()
    assert round_ends(10, 55) == [10, 20, 30, 40, 50, 55]
    assert (stop.studies, stop.reason) == (55, "cap")
    assert stop.widest == pytest.approx(_wilson_half(28, 55))


def test_the_widest_hypothesis_decides_and_only_a_complete_prefix_is_judged() -> None:
    two = [
        {"point": 0, "study": k, "n": 4, "seed": k, "verdicts": {"H1": "supported", "H2": v}}
        for k, v in enumerate(["supported", "not supported"] * 20)
    ]
    (stop,) = stopping(two, [(0, 4)], precision=0.1, batch=10, cap=40).values()
    assert stop.reason == "cap"  # H1 is precise from 20, H2 never
    gap = [r for r in _records(["supported"] * 40) if r["study"] != 13]
    (stop,) = stopping(gap, [(0, 4)], precision=0.1, batch=10, cap=40).values()
    assert (stop.studies, stop.reason, stop.next_end) == (10, "", 20)  # study 13 is missing


def _plan(batch: int = 7) -> StudiesPlan:
    return new_plan(
        "power",
        tiny_studies_protocol(),
        ns=[3, 4],
        studies=100,
        seed=5,
        precision=0.15,
        batch=batch,
    )


def _sorted(records: list[dict]) -> list[dict]:
    return sorted(records, key=lambda r: (r["point"], r["study"], r["n"]))


@pytest.fixture(scope="module")
def whole(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[dict]]:
    out = tmp_path_factory.mktemp("precision") / "whole"
    return out, execute(_plan(), out, runner=fake_study, progress=False)


def test_each_n_stops_on_its_own_and_later_rounds_run_only_the_open_n(whole) -> None:
    out, records = whole
    table = summarize(_plan(), records, out, figure=False).table
    took = dict(zip(table["n"], table["studies"], strict=False))
    assert table["stopped"].tolist() == ["precision"] * 4
    assert took[4] < took[3] < 100  # P = 0.97 at n = 4 is precise long before P = 0.5 at n = 3
    assert all(s % 7 == 0 for s in took.values())  # judged at round ends only
    assert (table["half_width"] <= 0.15).all()
    for r in records:  # the verdicts are the fake study's, and nothing beyond a stop counts
        assert r["verdicts"] == fake_verdicts(study_seed(5, r["study"]), r["n"])
        assert r["participants"] == (4 if r["study"] < took[4] else 3)
    assert sorted((r["study"], r["n"]) for r in records) == sorted(
        (k, n) for n in (3, 4) for k in range(took[n])
    )
    text = render_text(_plan(), summarize(_plan(), records, out, figure=False))
    assert f"n =   4: {took[4]} studies (every interval within +-" in text
    assert "rounds of 7" in text
    document = json.loads((out / "table.json").read_text())
    assert document["precision"] == 0.15 and document["max_studies"] == 100


@pytest.mark.parametrize("cut", [0, 1, 5, 18, 37, -1])
def test_a_run_killed_after_any_journal_line_resumes_to_the_same_table(whole, tmp_path, cut):
    out, records = whole
    lines = (out / JOURNAL).read_bytes().split(b"\n")[:-1]
    cut = len(lines) - 1 if cut == -1 else cut
    part = tmp_path / "part"
    part.mkdir()
    shutil.copy(out / "plan.json", part / "plan.json")
    (part / JOURNAL).write_bytes(b"".join(line + b"\n" for line in lines[:cut]) + b'{"poi')
    resumed = execute(_plan(), part, runner=fake_study, progress=False)
    assert _sorted(resumed) == _sorted(records)
    pd.testing.assert_frame_equal(
        summarize(_plan(), resumed, part, figure=False).table,
        summarize(_plan(), records, out, figure=False).table,
    )


def test_two_workers_count_the_same_studies_as_one(whole, tmp_path) -> None:
    _, records = whole
    two = execute(_plan(), tmp_path / "two", runner=fake_study, workers=2, progress=False)
    assert _sorted(two) == _sorted(records)


def test_a_plan_without_precision_stores_no_precision_keys() -> None:
    fixed = new_plan("power", tiny_studies_protocol(), ns=[3, 4], studies=2, seed=5).to_dict()
    assert "precision" not in fixed and "batch" not in fixed
    sized = _plan().to_dict()
    assert (sized["precision"], sized["batch"], sized["studies"]) == (0.15, 7, 100)
    assert StudiesPlan.from_dict(sized) == _plan()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--precision", "0.1", "--studies", "5"], "cap them with --max-studies"),
        (["--max-studies", "50"], "--max-studies caps --precision"),
        (["--precision", "0.7"], "precision must be in (0, 0.5]"),
    ],
)
def test_precision_options_that_do_not_fit_are_refused(extra, message, tmp_path, capsys) -> None:
    out = tmp_path / "power"
    code = main(["power", "--simulate", str(SMOKE), "--n", "3", "--out", str(out), *extra])
    assert code == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_a_round_runs_study_by_study_across_the_points(tmp_path) -> None:
    from study.studies.journal import ResultsJournal
    from study.studies.rounds import round_jobs, stops_of

    plan = new_plan(
        "sweep",
        tiny_studies_protocol(),
        ns=[3],
        studies=100,
        seed=5,
        points=({}, {}, {}),
        precision=0.15,
        batch=4,
    )
    journal = ResultsJournal(tmp_path)
    jobs = round_jobs(plan, tmp_path, journal, stops_of(plan, journal.records), {})
    order = [(job.point, job.study) for job in jobs]
    # stopped after any k jobs, no point is more than one study ahead of another
    assert order == [(p, s) for s in range(4) for p in range(3)]


def _partial_sweep(out: Path, studies: int) -> list[str]:
    """A sweep folder of two points with the first ``studies`` studies journaled; its command."""
    from study.protocol import load_protocol
    from study.studies import expand_grid

    argv = ["sweep", str(SMOKE), "--vary", "agree_cos=0.7,0.9", "--n", "3", "--seed", "5",
            "--precision", "0.15", "--out", str(out)]  # fmt: skip
    plan = new_plan(
        "sweep", load_protocol(SMOKE), ns=[3], studies=200, seed=5,
        points=expand_grid(["agree_cos=0.7,0.9"]), precision=0.15,
    )  # fmt: skip
    out.mkdir()
    (out / "plan.json").write_text(json.dumps(plan.to_dict()))
    lines = []
    for study in range(studies):
        for point in (0, 1):
            seed = study_seed(5, study)
            verdicts = fake_verdicts(seed, 3)
            if point == 1 and study % 4 == 0:  # the second setting flips H1 in every 4th study
                flipped = "not supported" if verdicts["H1"] == "supported" else "supported"
                verdicts = {**verdicts, "H1": flipped}
            record = {"point": point, "study": study, "n": 3, "seed": seed, "verdicts": verdicts}
            lines.append(json.dumps(record))
    (out / JOURNAL).write_text("".join(line + "\n" for line in lines))
    return argv


def test_report_only_tables_each_points_whole_prefix_and_pairs_the_points(tmp_path, capsys):
    out = tmp_path / "sweep"
    argv = _partial_sweep(out, 14)  # round 1 (10) whole, round 2 begun
    journal = (out / JOURNAL).read_bytes()
    assert main([*argv, "--report-only", "--reference", "1"]) == 0
    text = capsys.readouterr().out
    assert (out / JOURNAL).read_bytes() == journal and not (out / "runs").exists()
    table = pd.read_csv(out / "table.csv")
    assert set(table["studies"]) == {14} and set(table["stopped"]) == {"open"}
    assert "n =   3: 14 studies (open: widest +-" in text
    paired = pd.read_csv(out / "paired.csv")
    h1 = paired[paired["hypothesis"] == "H1"].iloc[0]
    supported0 = [fake_verdicts(study_seed(5, s), 3)["H1"] == "supported" for s in range(14)]
    lost = sum(supported0[s] for s in range(0, 14, 4))  # studies 0, 4, 8, 12 flip at point 1
    assert (h1["point"], h1["reference"], h1["studies"]) == (0, 1, 14)
    assert (h1["only_point"], h1["only_reference"]) == (lost, 4 - lost)
    assert h1["difference"] == pytest.approx((2 * lost - 4) / 14, abs=1e-4)  # csv: 4 decimals
    assert "against point 1, study by study" in text
    assert (out / "paired.png").read_bytes().startswith(b"\x89PNG")


def test_an_open_cell_counts_its_prefix_up_to_the_first_gap_and_a_stopped_one_its_stop() -> None:
    from analysis.power.precision import Stop, with_prefixes

    records = [
        {"point": 0, "study": k, "n": 4, "seed": k, "verdicts": {"H1": "supported"}}
        for k in (0, 1, 2, 3, 4, 5, 7)
    ]
    stops = {(0, 4): Stop(0, "", 1.0, 10), (1, 4): Stop(16, "precision", 0.09, 16)}
    out = with_prefixes(records, stops)
    assert out[0, 4].studies == 6 and out[0, 4].reason == "" and out[0, 4].next_end == 10
    assert out[0, 4].widest == pytest.approx(half_width(6, 6))
    assert out[1, 4] == stops[1, 4]


def test_report_only_refuses_a_folder_with_nothing_whole_or_no_plan(tmp_path, capsys):
    out = tmp_path / "sweep"
    argv = _partial_sweep(out, 0)
    assert main([*argv, "--report-only"]) == 2
    assert "nothing to report yet (0 studies journaled" in capsys.readouterr().err
    missing = tmp_path / "none"
    assert main([*argv[:-1], str(missing), "--report-only"]) == 2
    assert "holds no studies of studies" in capsys.readouterr().err
    assert not missing.exists()
    assert main([*argv, "--report-only", "--reference", "2"]) == 2
    assert "--reference 2: the sweep has points 0..1" in capsys.readouterr().err
