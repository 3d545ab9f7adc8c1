"""The LeRobot export: an episode per trial that ran, the values as recorded, atomicity."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from support.export_run import DT, SCHEMA_TRIALS, write_schema_run

from analysis.export import ExportError, export_lerobot, read_lerobot, task_sentence
from analysis.export.folder import PARTIAL_MARK, AtomicFolder
from analysis.export.stats import feature_stats
from analysis.schema import STEP_FIELDS, vector_columns
from study.cli import main


@pytest.fixture()
def run_folder(tmp_path: Path) -> Path:
    return write_schema_run(tmp_path / "run")


def _steps(run: Path) -> pd.DataFrame:
    return pd.concat(
        [pd.read_parquet(run / "steps" / f"{p}.parquet") for p in ("P1", "P2")], ignore_index=True
    )


def test_the_export_holds_one_episode_per_trial_that_ran_and_one_frame_per_step(
    run_folder, tmp_path
):
    summary = export_lerobot(run_folder, tmp_path / "ds")
    data = read_lerobot(tmp_path / "ds")
    ran = [t for t in SCHEMA_TRIALS if t[4]]
    assert summary.episodes == len(data.episodes) == len(ran) == 4
    assert summary.frames == len(data.frames) == sum(t[4] for t in ran) == len(_steps(run_folder))
    assert summary.left_out == ("P1/learn-002: skipped: no steps",)
    assert data.info["sari"]["left_out"] == ["P1/learn-002: skipped: no steps"]
    assert data.info["fps"] == 50 and isinstance(data.info["fps"], int)
    assert data.info["sari"]["code_revision"]["commit"] == "a" * 40
    assert list(data.episodes["length"]) == [t[4] for t in ran]
    assert list(data.episodes["trial_id"]) == [t[1] for t in ran]
    assert list(data.episodes["participant"]) == [t[0] for t in ran]
    assert list(data.episodes["condition"]) == [t[3] for t in ran]
    assert [list(x) for x in data.episodes["tasks"]] == [[task_sentence(t[2])] for t in ran]
    assert set(data.tasks.index) == {
        "Reach the cup",
        "Open the drawer",
        "Lift the glass",
        "Reach the soup can",
    }


def test_every_recorded_value_comes_back_unchanged_and_the_state_is_the_one_before_the_step(
    run_folder, tmp_path
):
    export_lerobot(run_folder, tmp_path / "ds")
    data = read_lerobot(tmp_path / "ds")
    steps = _steps(run_folder)
    trials = pd.read_parquet(run_folder / "trials.parquet")
    for ep in data.episodes.itertuples(index=False):
        rows = steps[(steps["participant"] == ep.participant) & (steps["trial_id"] == ep.trial_id)]
        for f in STEP_FIELDS:
            if f.name == "t":
                continue
            got = data.values(f.name, ep.episode_index)
            want = rows[list(f.columns)].to_numpy(dtype=f.dtype)
            assert got.dtype == np.dtype(f.dtype)
            np.testing.assert_array_equal(got, want, err_msg=f"{ep.trial_id} {f.name}")
        np.testing.assert_array_equal(
            data.values("action", ep.episode_index), rows[list(vector_columns("a_safe", 7))]
        )
        trial = trials[
            (trials["participant"] == ep.participant) & (trials["trial_id"] == ep.trial_id)
        ]
        start = trial[list(vector_columns("q_start", 7))].to_numpy()
        q = rows[list(vector_columns("q", 7))].to_numpy()
        np.testing.assert_array_equal(
            data.values("observation.state", ep.episode_index), np.vstack([start, q[:-1]])
        )
        frames = data.episode(ep.episode_index)
        np.testing.assert_allclose(frames["timestamp"], np.arange(ep.length) * DT, atol=1e-6)
        np.testing.assert_allclose(frames["timestamp"] + DT, rows["t"], atol=1e-6)
        assert list(frames["next.done"]) == [False] * (ep.length - 1) + [True]
        assert (
            int(ep.seed) == int(trial["seed"].iloc[0])
            and ep.model_round == trial["model_round"].iloc[0]
        )


def test_the_stats_are_those_of_the_frames(run_folder, tmp_path):
    export_lerobot(run_folder, tmp_path / "ds")
    data = read_lerobot(tmp_path / "ds")
    for name in ("q", "beta", "grasped", "filter_status", "index"):
        values = data.values(name).astype(float)
        stats = data.stats[name]
        np.testing.assert_allclose(stats["mean"], values.mean(axis=0), rtol=1e-12)
        np.testing.assert_allclose(stats["std"], values.std(axis=0), rtol=1e-12)
        np.testing.assert_array_equal(stats["min"], values.min(axis=0))
        np.testing.assert_array_equal(stats["max"], values.max(axis=0))
        assert stats["count"] == [len(values)]


@pytest.mark.parametrize("name", ["q", "action", "beta", "grasped", "filter_status", "timestamp"])
def test_the_quantiles_are_numpys_over_the_dataset_and_over_each_episode(
    run_folder, tmp_path, name
):
    export_lerobot(run_folder, tmp_path / "ds")
    data = read_lerobot(tmp_path / "ds")
    values = data.values(name).astype(float)
    for key, p in (("q01", 0.01), ("q10", 0.1), ("q50", 0.5), ("q90", 0.9), ("q99", 0.99)):
        np.testing.assert_allclose(data.stats[name][key], np.quantile(values, p, axis=0))
    episodes = pd.read_parquet(
        tmp_path / "ds" / "meta" / "episodes" / "chunk-000" / "file-000.parquet"
    )
    for ep in episodes.itertuples(index=False):
        lo, hi = int(ep.dataset_from_index), int(ep.dataset_to_index)
        mine = values[lo:hi]
        row = ep._asdict()
        stat = {
            k: np.asarray(episodes.loc[ep.episode_index, f"stats/{name}/{k}"])
            for k in ("min", "max", "mean", "std", "count", "q01", "q50", "q99")
        }
        np.testing.assert_array_equal(stat["min"], mine.min(axis=0))
        np.testing.assert_array_equal(stat["max"], mine.max(axis=0))
        np.testing.assert_allclose(stat["mean"], mine.mean(axis=0), rtol=1e-12)
        np.testing.assert_allclose(stat["std"], mine.std(axis=0), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(stat["q50"], np.median(mine, axis=0), rtol=1e-12)
        assert list(stat["count"]) == [hi - lo] == [row["length"]]
        # a quantile lies between the order statistics around it
        assert np.all(stat["min"] <= stat["q01"]) and np.all(stat["q99"] <= stat["max"])


def test_step_times_off_the_control_grid_are_refused_and_nothing_is_written(run_folder, tmp_path):
    path = run_folder / "steps" / "P2.parquet"
    steps = pd.read_parquet(path)
    steps.loc[3, "t"] += 0.004
    steps.to_parquet(path, index=False)
    with pytest.raises(ExportError, match=r"P2/learn-000: step 3 .* off the 0.02 s grid"):
        export_lerobot(run_folder, tmp_path / "ds")
    assert list(tmp_path.iterdir()) == [run_folder]


def test_a_failure_in_the_middle_of_an_export_leaves_no_dataset(run_folder, tmp_path, monkeypatch):
    calls = []
    original = AtomicFolder.write_bytes

    def failing(self, relative, data):
        calls.append(relative)
        if len(calls) == 3:
            raise ExportError("disk full (injected)")
        return original(self, relative, data)

    monkeypatch.setattr(AtomicFolder, "write_bytes", failing)
    with pytest.raises(ExportError, match="injected"):
        export_lerobot(run_folder, tmp_path / "ds")
    assert len(calls) == 3
    assert not (tmp_path / "ds").exists()
    assert not [p for p in tmp_path.iterdir() if PARTIAL_MARK in p.name]


def test_a_killed_export_leaves_only_a_hidden_partial_folder(tmp_path):
    folder = AtomicFolder(tmp_path / "ds")
    folder.write_bytes("meta/info.json", b"{}")  # then the process dies: no commit, no discard
    assert not (tmp_path / "ds").exists()
    assert [p.name.startswith(".ds" + PARTIAL_MARK) for p in tmp_path.iterdir()] == [True]


def test_an_existing_dataset_is_refused_unless_replaced(run_folder, tmp_path):
    export_lerobot(run_folder, tmp_path / "ds")
    with pytest.raises(ExportError, match="exists"):
        export_lerobot(run_folder, tmp_path / "ds")
    summary = export_lerobot(run_folder, tmp_path / "ds", overwrite=True)
    assert read_lerobot(summary.folder).info["total_frames"] == summary.frames
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ds", "run"]


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda d: (d / "data" / "chunk-000" / "file-000.parquet").unlink(), "missing"),
        (lambda d: (d / "meta" / "info.json").unlink(), "missing"),
        (lambda d: _edit_info(d, total_frames=3), "expected frames"),
        (lambda d: _edit_info(d, codebase_version="v2.1"), "codebase_version"),
        (lambda d: _edit_info(d, fps=25), "timestamps leave"),
    ],
)
def test_the_reader_refuses_a_dataset_that_breaks_the_layout(run_folder, tmp_path, damage, message):
    export_lerobot(run_folder, tmp_path / "ds")
    damage(tmp_path / "ds")
    with pytest.raises(ExportError, match=message):
        read_lerobot(tmp_path / "ds")


def _edit_info(folder: Path, **changes: object) -> None:
    path = folder / "meta" / "info.json"
    info = json.loads(path.read_text())
    info.update(changes)
    path.write_text(json.dumps(info))


def test_sari_export_prints_the_counts_it_read_back(run_folder, tmp_path, capsys):
    code = main(["export", str(run_folder), "--format", "lerobot", "--out", str(tmp_path / "ds")])
    out = capsys.readouterr().out
    assert code == 0
    assert "episodes: 4" in out and f"frames:   {sum(t[4] for t in SCHEMA_TRIALS)}" in out
    info = json.loads((tmp_path / "ds" / "meta" / "info.json").read_text())
    assert set(info["sari"]["exported_by"]) == {"code_revision", "versions"}
    assert main(["export", str(run_folder), "--format", "rlds", "--out", str(tmp_path / "x")]) == 2


def test_feature_stats_quantiles_match_a_hand_computation():
    # 0, 1, ..., 100: the p-quantile with linear interpolation is 100 p exactly
    stats = feature_stats(np.arange(101.0)[:, None])
    assert [stats[k] for k in ("q01", "q10", "q50", "q90", "q99")] == [
        [1.0],
        [10.0],
        [50.0],
        [90.0],
        [99.0],
    ]
    assert stats["count"] == [101] and stats["min"] == [0.0] and stats["max"] == [100.0]
    # two points 0 and 1: q10 lies a tenth of the way
    two = feature_stats(np.array([[0.0, 10.0], [1.0, 10.0]]))
    np.testing.assert_allclose(two["q10"], [0.1, 10.0])
    with pytest.raises(ValueError, match="frames"):
        feature_stats(np.zeros((0, 3)))
