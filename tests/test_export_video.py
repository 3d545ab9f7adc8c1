"""Rendered episode videos in the LeRobot export (needs PyAV, the ``video`` extra; else skipped).

A synthetic frame source paints frame k of every episode in a grey level that
encodes k, so decoding the written MP4 tells whether every frame is there, in
order, at the episode's length.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from support.export_run import SCHEMA_TRIALS, write_schema_run

from analysis.export import ExportError, export_lerobot, read_lerobot
from analysis.export.video import VIDEO_KEY
from study.cli import main

NO_AV = "PyAV is not installed (pip install -e '.[video]')"

H, W = 48, 64


def _grey(k: int) -> int:
    return (37 * k) % 200 + 20


class Painted:
    """Frame k of any episode is a flat grey picture of level :func:`_grey` (k)."""

    height, width = H, W

    def __init__(self, short: int = 0) -> None:
        self.short = short
        self.asked: list[tuple[str, str, int]] = []

    def frames(self, participant: str, trial_id: str, count: int) -> Iterator[np.ndarray]:
        self.asked.append((participant, trial_id, count))
        for k in range(count - self.short):
            yield np.full((H, W, 3), _grey(k), dtype=np.uint8)


def _decoded(path: Path) -> list[np.ndarray]:
    av = pytest.importorskip("av", reason=NO_AV)
    with av.open(str(path)) as container:
        return [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]


def test_every_episode_gets_a_video_with_one_picture_per_frame(tmp_path: Path) -> None:
    pytest.importorskip("av", reason=NO_AV)
    source = Painted()
    summary = export_lerobot(write_schema_run(tmp_path / "run"), tmp_path / "ds", video=source)
    info = json.loads((summary.folder / "meta" / "info.json").read_text())
    assert info["features"][VIDEO_KEY]["dtype"] == "video"
    assert info["features"][VIDEO_KEY]["shape"] == [H, W, 3]
    episodes = pd.read_parquet(summary.folder / "meta/episodes/chunk-000/file-000.parquet")
    ran = [(p, t, n) for p, t, _, _, n in SCHEMA_TRIALS if n]
    assert sorted(source.asked) == sorted(ran)
    for ep in episodes.itertuples(index=False):
        row = ep._asdict()
        file = int(episodes.loc[ep.episode_index, f"videos/{VIDEO_KEY}/file_index"])
        path = summary.folder / info["video_path"].format(
            video_key=VIDEO_KEY, chunk_index=0, file_index=file
        )
        pictures = _decoded(path)
        assert len(pictures) == row["length"]
        levels = [float(p.mean()) for p in pictures]
        np.testing.assert_allclose(levels, [_grey(k) for k in range(row["length"])], atol=4)
        to = float(episodes.loc[ep.episode_index, f"videos/{VIDEO_KEY}/to_timestamp"])
        assert to == pytest.approx(row["length"] / info["fps"])
    # the feature's stats: per channel over sampled pictures in [0, 1], shaped (3, 1, 1)
    data = read_lerobot(summary.folder)
    mean = np.asarray(data.stats[VIDEO_KEY]["mean"])
    assert mean.shape == (3, 1, 1)
    every = [_grey(k) / 255 for _, _, _, _, n in SCHEMA_TRIALS for k in range(n)]
    assert float(mean[0, 0, 0]) == pytest.approx(np.mean(every), abs=0.02)


def test_a_source_short_of_pictures_is_refused_and_nothing_is_written(tmp_path: Path) -> None:
    pytest.importorskip("av", reason=NO_AV)
    with pytest.raises(ExportError, match="pictures for"):
        export_lerobot(write_schema_run(tmp_path / "run"), tmp_path / "ds", video=Painted(1))
    assert not (tmp_path / "ds").exists()


def test_sari_export_video_renders_each_frame_of_the_recorded_poses(tmp_path: Path) -> None:
    pytest.importorskip("av", reason=NO_AV)
    run = write_schema_run(tmp_path / "run")
    out = tmp_path / "ds"
    assert main(["export", str(run), "--format", "lerobot", "--out", str(out), "--video"]) == 0
    info = json.loads((out / "meta" / "info.json").read_text())
    episodes = pd.read_parquet(out / "meta/episodes/chunk-000/file-000.parquet")
    first = episodes.iloc[0]
    path = out / info["video_path"].format(video_key=VIDEO_KEY, chunk_index=0, file_index=0)
    pictures = _decoded(path)
    assert len(pictures) == int(first["length"])
    assert pictures[0].shape == tuple(info["features"][VIDEO_KEY]["shape"])
    # the arm moves over the trial (a random walk of the joints): the pictures change
    assert np.abs(pictures[-1].astype(int) - pictures[0].astype(int)).mean() > 0.5


def test_without_pyav_video_export_names_the_extra(tmp_path: Path, monkeypatch, capsys) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "av" else real(name, *a)
    )
    run = write_schema_run(tmp_path / "run")
    code = main(
        ["export", str(run), "--format", "lerobot", "--out", str(tmp_path / "ds"), "--video"]
    )
    assert code == 2
    assert ".[video]" in capsys.readouterr().err
    assert not (tmp_path / "ds").exists()


def test_rendered_pictures_are_held_between_renders(tmp_path: Path) -> None:
    from study.replay.video import RenderedTrials

    run = write_schema_run(tmp_path / "run")
    participant, trial_id, _, _, n = SCHEMA_TRIALS[0]
    held = RenderedTrials(run, width=64, height=48, every=5)
    fresh = RenderedTrials(run, width=64, height=48, every=1)
    try:
        a = list(held.frames(participant, trial_id, n))
        b = list(fresh.frames(participant, trial_id, n))
    finally:
        held.close()
        fresh.close()
    assert len(a) == len(b) == n and a[0].shape == (48, 64, 3)
    for k in range(n):  # frame k shows the picture rendered at the last multiple of 5
        np.testing.assert_array_equal(a[k], b[k - k % 5])
    with pytest.raises(ValueError, match="every"):
        RenderedTrials(run, every=0)


def test_pictures_are_shrunk_for_their_statistics() -> None:
    from analysis.export.video import STATS_SIDE, shrink

    picture = np.arange(240 * 320 * 3, dtype=np.int64).reshape(240, 320, 3)
    small = shrink(picture)
    assert max(small.shape[:2]) <= STATS_SIDE and small.shape[2] == 3
    np.testing.assert_array_equal(small, picture[::4, ::4])  # 320 / 80: every 4th pixel
    tiny = np.zeros((48, 64, 3))
    assert shrink(tiny).shape == tiny.shape  # already small: unchanged
