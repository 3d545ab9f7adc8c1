"""Read a LeRobot v3.0 dataset by its documented layout, checking it on the way.

:func:`read_lerobot` is an independent reader (no LeRobot installed): it opens
``meta/info.json``, the tasks, the episodes and every data file the episodes
point to, and checks what a loader relies on: the format version, the totals,
that each episode's frames lie in its file at ``dataset_from_index`` ..
``dataset_to_index`` with ``frame_index`` 0, 1, ... and ``timestamp`` equal to
``frame_index / fps``, that ``index`` runs over the dataset without gaps, that
every task index names a task, and that each frame column has the dtype and
shape its feature declares.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from analysis.export.folder import ExportError
from analysis.export.lerobot import (
    CODEBASE_VERSION,
    EPISODES_PATH,
    INFO_PATH,
    STATS_PATH,
    TASKS_PATH,
)

_INFO_KEYS = (
    "codebase_version",
    "fps",
    "features",
    "total_episodes",
    "total_frames",
    "total_tasks",
    "chunks_size",
    "data_path",
)
_EPISODE_KEYS = (
    "episode_index",
    "tasks",
    "length",
    "data/chunk_index",
    "data/file_index",
    "dataset_from_index",
    "dataset_to_index",
)
TIMESTAMP_TOLERANCE_S = 1e-4
"""How far a timestamp may be from ``frame_index / fps`` [s] (LeRobot's default tolerance)."""


@dataclass(frozen=True, eq=False)
class LeRobotExport:
    """A LeRobot dataset as read from disk.

    Attributes:
        folder: The dataset folder.
        info: ``meta/info.json``.
        stats: ``meta/stats.json`` (empty when absent).
        tasks: Task sentence (index) -> ``task_index``.
        episodes: One row per episode, in episode order.
        frames: Every frame, in ``index`` order.
    """

    folder: Path
    info: dict[str, Any] = field(repr=False)
    stats: dict[str, Any] = field(repr=False)
    tasks: pd.DataFrame = field(repr=False)
    episodes: pd.DataFrame = field(repr=False)
    frames: pd.DataFrame = field(repr=False)

    def episode(self, episode_index: int) -> pd.DataFrame:
        """The frames of one episode."""
        return self.frames[self.frames["episode_index"] == episode_index]

    def values(self, name: str, episode_index: int | None = None) -> np.ndarray:
        """A feature's values as an (frames, width) array, of one episode or all."""
        frames = self.frames if episode_index is None else self.episode(episode_index)
        column = frames[name].to_numpy()
        if len(column) and isinstance(column[0], np.ndarray | list):
            return np.stack([np.asarray(v) for v in column])
        return column.reshape(-1, 1)


def _json(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ExportError(f"{path}: missing (not a complete LeRobot dataset)")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ExportError(f"{path}: not valid JSON ({exc})") from exc
    if not isinstance(data, dict):
        raise ExportError(f"{path}: expected a JSON object")
    return data


def _parquet(path: Path) -> pa.Table:
    if not path.is_file():
        raise ExportError(f"{path}: missing")
    try:
        return pq.read_table(path)
    except (OSError, pa.ArrowException) as exc:
        raise ExportError(f"{path}: not a readable parquet file ({exc})") from exc


def _check_column(name: str, spec: dict[str, Any], column: pa.ChunkedArray, where: Path) -> None:
    shape = list(spec["shape"])
    kind = column.type
    width = 1
    if pa.types.is_fixed_size_list(kind) or pa.types.is_list(kind):
        kind = kind.value_type
        lengths = pa.compute.list_value_length(column)
        found = set(lengths.to_pylist())
        if len(found) > 1:
            raise ExportError(f"{where}: column {name!r} has rows of widths {sorted(found)}")
        width = found.pop() if found else shape[0]
    if [width] != shape:
        raise ExportError(f"{where}: column {name!r} has width {width}, its feature says {shape}")
    if pa.types.is_string(kind) or pa.types.is_large_string(kind):
        found_dtype = "string"
    else:
        found_dtype = np.dtype(kind.to_pandas_dtype()).name
    if found_dtype != spec["dtype"]:
        raise ExportError(f"{where}: column {name!r} is {kind}, its feature says {spec['dtype']}")


def read_lerobot(folder: str | Path) -> LeRobotExport:
    """Read and check a LeRobot v3.0 dataset folder.

    Args:
        folder: The dataset folder.

    Returns:
        The dataset.

    Raises:
        ExportError: Naming the file and what is wrong, when the folder does not
            hold the documented layout.
    """
    root = Path(folder)
    info = _json(root / INFO_PATH)
    absent = [k for k in _INFO_KEYS if k not in info]
    if absent:
        raise ExportError(f"{root / INFO_PATH}: lacks {absent}")
    if info["codebase_version"] != CODEBASE_VERSION:
        raise ExportError(
            f"{root / INFO_PATH}: codebase_version {info['codebase_version']!r}, "
            f"this reader reads {CODEBASE_VERSION}"
        )
    fps = float(info["fps"])
    features: dict[str, Any] = info["features"]
    stats = _json(root / STATS_PATH) if (root / STATS_PATH).exists() else {}
    tasks = _parquet(root / TASKS_PATH).to_pandas()
    if "task_index" not in tasks.columns or len(tasks) != info["total_tasks"]:
        raise ExportError(f"{root / TASKS_PATH}: expected {info['total_tasks']} task rows")
    episodes = _parquet(root / EPISODES_PATH).to_pandas()
    missing = [k for k in _EPISODE_KEYS if k not in episodes.columns]
    if missing:
        raise ExportError(f"{root / EPISODES_PATH}: lacks columns {missing}")
    episodes = episodes.sort_values("episode_index").reset_index(drop=True)
    if len(episodes) != info["total_episodes"] or not np.array_equal(
        episodes["episode_index"], np.arange(len(episodes))
    ):
        raise ExportError(
            f"{root / EPISODES_PATH}: expected episodes 0..{info['total_episodes'] - 1}"
        )

    parts: list[pd.DataFrame] = []
    files = episodes[["data/chunk_index", "data/file_index"]].drop_duplicates()
    for chunk, file in files.itertuples(index=False):
        path = root / info["data_path"].format(chunk_index=int(chunk), file_index=int(file))
        table = _parquet(path)
        for name, spec in features.items():
            if spec["dtype"] in ("video", "image"):
                continue
            if name not in table.column_names:
                raise ExportError(f"{path}: lacks the column of feature {name!r}")
            _check_column(name, spec, table[name], path)
        parts.append(table.to_pandas())
    frames = pd.concat(parts, ignore_index=True).sort_values("index", kind="stable")
    frames = frames.reset_index(drop=True)
    if len(frames) != info["total_frames"] or not np.array_equal(
        frames["index"], np.arange(len(frames))
    ):
        raise ExportError(
            f"{root}: expected frames with index 0..{info['total_frames'] - 1}, "
            f"found {len(frames)} frames"
        )
    for ep in episodes.itertuples(index=False):
        lo, hi = int(ep.dataset_from_index), int(ep.dataset_to_index)
        rows = frames.iloc[lo:hi]
        where = f"{root}: episode {ep.episode_index}"
        if hi - lo != ep.length or not (rows["episode_index"] == ep.episode_index).all():
            raise ExportError(f"{where}: frames {lo}..{hi} are not its {ep.length} frames")
        if not np.array_equal(rows["frame_index"], np.arange(hi - lo)):
            raise ExportError(f"{where}: frame_index does not run 0..{hi - lo - 1}")
        off = np.abs(rows["timestamp"].to_numpy(float) - rows["frame_index"].to_numpy() / fps)
        if off.max(initial=0.0) > TIMESTAMP_TOLERANCE_S:
            raise ExportError(f"{where}: timestamps leave the 1/fps grid by {off.max():.3g} s")
    unknown = set(frames["task_index"]) - set(tasks["task_index"])
    if unknown:
        raise ExportError(f"{root}: frames name task indices {sorted(unknown)} not in the tasks")
    return LeRobotExport(root, info, stats, tasks, episodes, frames)
