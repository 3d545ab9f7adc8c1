"""Write a run folder as a LeRobot v3.0 dataset: one episode per trial that ran.

Layout written (LeRobot's ``codebase_version`` ``v3.0``)::

    meta/info.json                          fps, features, totals, path templates, "sari" block
    meta/stats.json                         per feature: min, max, mean, std, count, q01..q99
    meta/tasks.parquet                      task sentence (index) -> task_index
    meta/episodes/chunk-000/file-000.parquet one row per episode: the trial's metadata
                                            and the episode's stats/<feature>/<stat>
    data/chunk-CCC/file-FFF.parquet         the frames, episodes never split across files
    videos/<key>/chunk-CCC/file-FFF.mp4     with a frame source: one video per episode

Frames come from ``steps/<participant>.parquet`` with the values as recorded
(the features are those of :mod:`analysis.export.features`); ``fps`` is
``1/dt`` and a frame's ``timestamp`` its step's start on that grid. A
recording whose step times leave the grid is refused (naming the trial), as is
a run whose trials have different control periods. Skipped trials have no
steps and are left out, listed with their reason under ``info["sari"]
["left_out"]``; superseded attempts of a redone trial are kept as episodes
with ``included = false`` (they ran, but the analysis counts only the last).

Everything is built in a temp folder beside the target and renamed into place
at the end (:class:`analysis.export.folder.AtomicFolder`).
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from analysis.export.features import DONE, FEATURES, INDEX_FEATURES, STATE, info_features
from analysis.export.folder import AtomicFolder, ExportError
from analysis.export.stats import episode_stat_columns, feature_stats
from analysis.export.tasks import task_sentence
from analysis.export.video import (
    VIDEO_KEY,
    FrameSource,
    episode_video_columns,
    pick_codec,
    video_feature,
    write_videos,
)
from analysis.layout import META
from analysis.load import load
from analysis.schema import N_JOINTS, vector_columns

CODEBASE_VERSION = "v3.0"
"""The LeRobot dataset format version written."""

CHUNKS_SIZE = 1000
"""Files per chunk folder (LeRobot's default)."""
DATA_FILE_MB = 100
"""Largest data file [MiB of uncompressed values] (LeRobot's default)."""
VIDEO_FILE_MB = 200
"""Largest video file [MiB] (LeRobot's default; videos are written one per episode)."""

DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
VIDEO_PATH = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
EPISODES_PATH = "meta/episodes/chunk-000/file-000.parquet"
INFO_PATH, STATS_PATH, TASKS_PATH = "meta/info.json", "meta/stats.json", "meta/tasks.parquet"

TIME_TOLERANCE_S = 1e-6
"""Largest distance of a recorded step time from its grid point ``(k + 1) * dt`` [s]."""

EPISODE_METADATA: Mapping[str, pa.DataType] = MappingProxyType(
    {
        "participant": pa.string(),
        "trial_id": pa.string(),
        "task": pa.string(),
        "phase": pa.string(),
        "condition": pa.string(),
        "repetition": pa.int64(),
        "attempt": pa.int64(),
        "model_round": pa.int64(),
        "outcome": pa.string(),
        "success": pa.bool_(),
        "seed": pa.int64(),
        "duration_s": pa.float64(),
        "included": pa.bool_(),
    }
)
"""Trial columns copied to each episode's row, with their types (absent ones are null)."""


@dataclass(frozen=True)
class ExportSummary:
    """What an export wrote.

    Attributes:
        folder: The dataset folder.
        episodes: Number of episodes (trials that ran).
        frames: Number of frames (control steps).
        fps: Frames per second [1/s] (an int when ``1/dt`` is whole, as LeRobot expects).
        tasks: The task sentences, by task index.
        left_out: ``participant/trial_id: reason`` of each trial not exported.
    """

    folder: Path
    episodes: int
    frames: int
    fps: int | float
    tasks: tuple[str, ...]
    left_out: tuple[str, ...]


def _fps(trials: pd.DataFrame) -> tuple[float, int | float]:
    dts = pd.to_numeric(trials["dt"]).to_numpy(dtype=float)
    if not len(dts) or not np.all(np.isfinite(dts)) or np.any(dts <= 0):
        raise ExportError(f"trials need a positive control period dt, got {sorted(set(dts))}")
    if np.ptp(dts) > 1e-12:
        raise ExportError(f"trials have different control periods dt: {sorted(set(dts))} s")
    dt = float(dts[0])
    fps = 1.0 / dt
    return dt, round(fps) if abs(fps - round(fps)) < 1e-9 else fps


def _episode_arrays(
    steps: pd.DataFrame, row: Mapping[str, Any], dt: float
) -> dict[str, np.ndarray]:
    """The feature arrays of one trial's steps (checked against the time grid)."""
    where = f"{row['participant']}/{row['trial_id']}"
    n = len(steps)
    t = steps["t"].to_numpy(dtype=float)
    grid = dt * np.arange(1, n + 1)
    off = np.abs(t - grid)
    if off.max(initial=0.0) > TIME_TOLERANCE_S:
        k = int(off.argmax())
        raise ExportError(
            f"trial {where}: step {k} is at t = {t[k]:.9g} s, off the {dt:g} s grid point "
            f"{grid[k]:.9g} s (broken timestamps: not exported)"
        )
    out: dict[str, np.ndarray] = {}
    for f in FEATURES:
        values = steps[list(f.columns)].to_numpy(dtype=np.dtype(f.dtype))
        if f.name == STATE:
            start = np.array([[row[c] for c in vector_columns("q_start", N_JOINTS)]], dtype=float)
            values = np.vstack([start, values[:-1]])
        out[f.name] = values
    done = np.zeros((n, 1), dtype=bool)
    done[-1] = True
    out[DONE] = done
    out["frame_index"] = np.arange(n, dtype=np.int64)[:, None]
    out["timestamp"] = (out["frame_index"] * dt).astype(np.float32)
    return out


def _column(values: np.ndarray) -> pa.Array:
    if values.shape[1] == 1:
        return pa.array(values[:, 0])
    flat = pa.array(np.ascontiguousarray(values).reshape(-1))
    return pa.FixedSizeListArray.from_arrays(flat, values.shape[1])


def _parquet_bytes(table: pa.Table) -> bytes:
    sink = io.BytesIO()
    pq.write_table(table, sink, compression="snappy")
    return sink.getvalue()


def _json_bytes(obj: Any) -> bytes:
    return (json.dumps(obj, indent=2, allow_nan=False) + "\n").encode()


def _episodes_of_run(run_dir: Path) -> tuple[pd.DataFrame, dict[str, pd.DataFrame], list[str]]:
    """The trials to export (participant order kept), their steps by key, and those left out."""
    run = load(run_dir)
    trials = run.all_trials.copy()
    trials["_order"] = np.arange(len(trials))
    trials = trials.sort_values(["participant", "_order"], kind="stable")
    steps: dict[str, pd.DataFrame] = {}
    left_out: list[str] = []
    keep = []
    for participant in run.participants:
        table = run.steps_of(participant)
        for trial_id, group in table.groupby("trial_id", sort=False):
            steps[f"{participant}/{trial_id}"] = group
    for i, row in trials.iterrows():
        key = f"{row['participant']}/{row['trial_id']}"
        outcome = str(row.get("outcome", ""))
        if key not in steps:
            reason = "skipped: no steps" if outcome == "skipped" else "no steps recorded"
            left_out.append(f"{key}: {reason}")
        else:
            keep.append(i)
    return trials.loc[keep].drop(columns="_order"), steps, left_out


def export_lerobot(
    run_dir: str | Path,
    out_dir: str | Path,
    *,
    overwrite: bool = False,
    exported_by: Mapping[str, Any] | None = None,
    video: FrameSource | None = None,
) -> ExportSummary:
    """Export a run folder as a LeRobot v3.0 dataset in ``out_dir``.

    Args:
        run_dir: The run folder (``sari run``).
        out_dir: The dataset folder to create.
        overwrite: Replace an existing ``out_dir``.
        exported_by: Provenance of the exporting code (e.g. its code revision),
            recorded under ``info["sari"]["exported_by"]``.
        video: Pictures of each trial, one per frame, written as the video
            feature :data:`~analysis.export.video.VIDEO_KEY` (needs PyAV).

    Returns:
        What was written.

    Raises:
        ExportError: If ``out_dir`` exists, the run has no trial with steps, the
            step tables lack a schema column, step times leave the control grid,
            or writing fails; nothing is left under ``out_dir`` then.
        RunFolderError: If the run folder cannot be read.
    """
    run_dir = Path(run_dir)
    trials, steps, left_out = _episodes_of_run(run_dir)
    if trials.empty:
        raise ExportError(f"{run_dir}: no trial with recorded steps to export")
    meta = json.loads((run_dir / META).read_text(encoding="utf-8"))
    dt, fps = _fps(trials)
    codec = pick_codec() if video is not None else ""  # before anything is written
    needed = [c for f in FEATURES for c in f.columns]
    sample = next(iter(steps.values()))
    missing = [c for c in ("t", *needed) if c not in sample.columns]
    if missing:
        raise ExportError(f"{run_dir}: the step tables lack schema columns {missing}")

    per_episode, rows, sentences = _episodes(trials, steps, dt)
    names = [*(f.name for f in FEATURES), DONE, *INDEX_FEATURES]
    files, total = _data_files(per_episode, rows, names)

    with AtomicFolder(out_dir, overwrite=overwrite) as folder:
        for number, eps in enumerate(files):
            chunk, file = divmod(number, CHUNKS_SIZE)
            table = pa.table(
                {k: _column(np.concatenate([per_episode[e][k] for e in eps])) for k in names}
            )
            folder.write_bytes(
                DATA_PATH.format(chunk_index=chunk, file_index=file), _parquet_bytes(table)
            )
            for e in eps:
                rows[e]["data/chunk_index"], rows[e]["data/file_index"] = chunk, file
        video_stats = (
            write_videos(folder, rows, video, fps, codec, VIDEO_PATH, CHUNKS_SIZE)
            if video is not None
            else None
        )
        folder.write_bytes(EPISODES_PATH, _parquet_bytes(_episode_table(rows, per_episode, names)))
        tasks = pd.DataFrame({"task_index": list(sentences.values())}, index=list(sentences))
        folder.write_bytes(TASKS_PATH, _parquet_bytes(pa.Table.from_pandas(tasks)))
        stats = {k: feature_stats(np.concatenate([a[k] for a in per_episode])) for k in names}
        features = info_features()
        if video is not None and video_stats is not None:
            stats[VIDEO_KEY] = video_stats
            features[VIDEO_KEY] = video_feature(video.height, video.width, fps, codec)
        folder.write_bytes(STATS_PATH, _json_bytes(stats))
        info = {
            **_info(len(rows), total, len(sentences), fps, video is not None),
            "features": features,
            "sari": _provenance(run_dir, meta, exported_by, dt, left_out),
        }
        folder.write_bytes(INFO_PATH, _json_bytes(info))  # last: a folder with it is whole
        path = folder.commit()
    return ExportSummary(path, len(rows), total, fps, tuple(sentences), tuple(left_out))


def _episodes(
    trials: pd.DataFrame, steps: Mapping[str, pd.DataFrame], dt: float
) -> tuple[list[dict[str, np.ndarray]], list[dict[str, Any]], dict[str, int]]:
    """Every trial as an episode: its frame arrays, its row of metadata, and the task sentences.

    Returns:
        The arrays per episode, the rows (with ``episode_index``, ``length`` and
        ``sentence``), and every task sentence's index, in order of first use.
    """
    sentences: dict[str, int] = {}
    per_episode: list[dict[str, np.ndarray]] = []
    rows: list[dict[str, Any]] = []
    for ep, (_, row) in enumerate(trials.iterrows()):
        record = {str(k): v for k, v in row.items()}
        arrays = _episode_arrays(steps[f"{row['participant']}/{row['trial_id']}"], record, dt)
        task_index = sentences.setdefault(task_sentence(row["task"]), len(sentences))
        n = len(arrays["frame_index"])
        arrays["episode_index"] = np.full((n, 1), ep, dtype=np.int64)
        arrays["task_index"] = np.full((n, 1), task_index, dtype=np.int64)
        per_episode.append(arrays)
        rows.append(
            {**row, "episode_index": ep, "length": n, "sentence": task_sentence(row["task"])}
        )
    return per_episode, rows, sentences


def _data_files(
    per_episode: list[dict[str, np.ndarray]], rows: list[dict[str, Any]], names: list[str]
) -> tuple[list[list[int]], int]:
    """The episodes of each data file (at most :data:`DATA_FILE_MB`) and the number of frames.

    Numbers the frames: every episode's ``index`` array, its row's ``dataset_*_index``.
    """
    first = per_episode[0]
    bytes_per_frame = 8 + sum(first[k].shape[1] * first[k].itemsize for k in names if k in first)
    budget = max(1, (DATA_FILE_MB * 2**20) // bytes_per_frame)
    files: list[list[int]] = [[]]
    start = 0
    for ep, arrays in enumerate(per_episode):
        n = len(arrays["frame_index"])
        in_file = sum(len(per_episode[e]["frame_index"]) for e in files[-1])
        if files[-1] and in_file + n > budget:
            files.append([])
        files[-1].append(ep)
        arrays["index"] = np.arange(start, start + n, dtype=np.int64)[:, None]
        rows[ep]["dataset_from_index"], rows[ep]["dataset_to_index"] = start, start + n
        start += n
    return files, start


def _info(episodes: int, frames: int, tasks: int, fps: int | float, video: bool) -> dict[str, Any]:
    """LeRobot's own keys of ``meta/info.json`` (the features and sari's provenance apart)."""
    return {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": "franka_panda",
        "total_episodes": episodes,
        "total_frames": frames,
        "total_tasks": tasks,
        "chunks_size": CHUNKS_SIZE,
        "data_files_size_in_mb": DATA_FILE_MB,
        "video_files_size_in_mb": VIDEO_FILE_MB,
        "fps": fps,
        "splits": {"train": f"0:{episodes}"},
        "data_path": DATA_PATH,
        "video_path": VIDEO_PATH if video else None,
    }


def _provenance(
    run_dir: Path,
    meta: Mapping[str, Any],
    exported_by: Mapping[str, Any] | None,
    dt: float,
    left_out: list[str],
) -> dict[str, Any]:
    """``info["sari"]``: the run, its protocol and code, the exporting code, what was left out."""
    return {
        "run": run_dir.name,
        "study": (meta.get("protocol") or {}).get("study"),
        "seed": meta.get("seed"),
        "protocol_sha256": meta.get("protocol_sha256"),
        "versions": meta.get("versions"),
        "code_revision": meta.get("code_revision"),
        "exported_by": dict(exported_by) if exported_by is not None else None,
        "dt": dt,
        "left_out": left_out,
        "docs": {f.name: f.doc for f in FEATURES},
    }


def _episode_table(
    rows: list[dict[str, Any]], per_episode: list[dict[str, np.ndarray]], names: list[str]
) -> pa.Table:
    """The episodes table: LeRobot's columns, the trials' metadata, each episode's stats."""

    def values(key: str) -> list[Any]:
        out = [r.get(key) for r in rows]
        return [None if v is None or (isinstance(v, float) and math.isnan(v)) else v for v in out]

    columns: dict[str, pa.Array] = {
        "episode_index": pa.array(values("episode_index"), pa.int64()),
        "tasks": pa.array([[r["sentence"]] for r in rows], pa.list_(pa.string())),
        "length": pa.array(values("length"), pa.int64()),
    }
    for key in ("data/chunk_index", "data/file_index", "dataset_from_index", "dataset_to_index"):
        columns[key] = pa.array(values(key), pa.int64())
    columns["meta/episodes/chunk_index"] = pa.array([0] * len(rows), pa.int64())
    columns["meta/episodes/file_index"] = pa.array([0] * len(rows), pa.int64())
    for key, kind in EPISODE_METADATA.items():
        vals = values(key)
        if kind == pa.string():
            vals = [None if v is None else str(v) for v in vals]
        elif kind == pa.bool_():
            vals = [None if v is None else bool(v) for v in vals]
        elif kind == pa.int64():
            vals = [None if v is None else int(v) for v in vals]
        columns[key] = pa.array(vals, kind)
    columns.update(episode_stat_columns(per_episode, names))
    columns.update(episode_video_columns(rows))
    return pa.table(columns)
