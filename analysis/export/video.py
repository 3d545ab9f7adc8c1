"""Rendered episode videos for a LeRobot export: the feature, the encoding, the statistics.

The pictures come from a :class:`FrameSource` the caller hands in (``sari
export --video`` renders the recorded poses with :mod:`study.replay`; this
package has no robot). Each episode is one MP4 file,
``videos/<key>/chunk-CCC/file-FFF.mp4`` with the episode's index as file
number, one picture per frame at the dataset's fps, so that an episode's
``from_timestamp`` is 0 and its ``to_timestamp`` its length over fps (LeRobot
reads the frame at ``from_timestamp + timestamp``). Encoding needs PyAV (the
``video`` install extra); without it the export stops with a message naming
the extra before it writes anything.

LeRobot's writer stores a video feature's statistics per colour channel over
sampled pictures scaled to [0, 1], with shape ``(3, 1, 1)``; so does
:func:`image_stats` (quantiles included, as for the other features). As
LeRobot's, the pictures are sampled and shrunk first: :data:`STATS_PICTURES`
per episode, every ``k``-th pixel so that the longer side is at most
:data:`STATS_SIDE`, and the whole dataset's statistics from at most
:data:`DATASET_PICTURES` of them (all pixels of all pictures of a run would
take gigabytes).
"""

from __future__ import annotations

import io
import os
from collections.abc import Iterable, Iterator
from typing import Any, Protocol

import numpy as np
import pyarrow as pa

from analysis.export.folder import AtomicFolder, ExportError
from analysis.export.stats import QUANTILES, feature_stats

VIDEO_KEY = "observation.images.front"
"""The exported camera's feature name (LeRobot's ``observation.images.*``)."""

CODECS = ("libx264", "libsvtav1")
"""Encoders tried in order; the first PyAV has is used. H.264 first: on 320x240 pictures
it encoded ten times faster than SVT-AV1 (LeRobot's own default), whose setup alone took
0.7 s per episode; LeRobot's decoders read both."""

PIX_FMT = "yuv420p"
"""Pixel format of the written videos (what LeRobot's decoders expect)."""

STATS_PICTURES = 100
"""Pictures per episode sampled (evenly) for the video feature's statistics."""

STATS_SIDE = 80
"""Longest side [px] of a picture as its statistics see it (every k-th pixel)."""

DATASET_PICTURES = 2000
"""Most sampled pictures the whole dataset's video statistics are computed from."""


def shrink(picture: np.ndarray, side: int = STATS_SIDE) -> np.ndarray:
    """Every k-th pixel of ``picture`` in both directions, the longer side at most ``side``."""
    k = max(1, -(-max(picture.shape[:2]) // side))
    return picture[::k, ::k]


class FrameSource(Protocol):
    """Pictures of the recorded trials, one per exported frame.

    Attributes:
        height: Picture height [px] (even: yuv420p halves it).
        width: Picture width [px] (even).
    """

    height: int
    width: int

    def frames(self, participant: str, trial_id: str, count: int) -> Iterator[np.ndarray]:
        """``count`` RGB pictures (height, width, 3) uint8 of the trial, frame by frame."""
        ...


def _av() -> Any:
    try:
        import av
    except ImportError:
        raise ExportError(
            "video export needs PyAV, which this install lacks: pip install -e '.[video]'"
        ) from None
    return av


def pick_codec() -> str:
    """The first of :data:`CODECS` this PyAV can encode with.

    Raises:
        ExportError: If PyAV is missing or has none of them.
    """
    av = _av()
    for name in CODECS:
        if name in av.codecs_available:
            return name
    raise ExportError(f"PyAV has none of the video encoders {list(CODECS)}")


def video_feature(height: int, width: int, fps: float, codec: str) -> dict[str, Any]:
    """The feature's entry in ``info.json``, with LeRobot's ``video.*`` info."""
    return {
        "dtype": "video",
        "shape": [height, width, 3],
        "names": ["height", "width", "channels"],
        "info": {
            "video.height": height,
            "video.width": width,
            "video.codec": "av1" if codec == "libsvtav1" else "h264",
            "video.pix_fmt": PIX_FMT,
            "video.is_depth_map": False,
            "video.fps": fps,
            "video.channels": 3,
            "has_audio": False,
        },
    }


def encode(pictures: Iterable[np.ndarray], fps: int | float, codec: str) -> tuple[bytes, int]:
    """Encode RGB pictures as an MP4 file at ``fps``.

    Returns:
        The file's bytes and the number of pictures written.

    Raises:
        ExportError: If a picture is not (height, width, 3) uint8 of the first one's size.
    """
    av = _av()
    from fractions import Fraction

    os.environ.setdefault("SVT_LOG", "1")  # SVT-AV1 prints ~20 lines per encoder otherwise
    buffer = io.BytesIO()
    count = 0
    with av.open(buffer, mode="w", format="mp4") as container:
        stream = None
        for picture in pictures:
            if stream is None:
                h, w = picture.shape[:2]
                stream = container.add_stream(codec, rate=Fraction(fps).limit_denominator(1000))
                stream.width, stream.height, stream.pix_fmt = w, h, PIX_FMT
            if picture.shape != (stream.height, stream.width, 3) or picture.dtype != np.uint8:
                raise ExportError(
                    f"picture {count}: expected ({stream.height}, {stream.width}, 3) uint8, "
                    f"got {picture.shape} {picture.dtype}"
                )
            frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(picture), format="rgb24")
            for packet in stream.encode(frame):
                container.mux(packet)
            count += 1
        if stream is not None:
            for packet in stream.encode():
                container.mux(packet)
    return buffer.getvalue(), count


def image_stats(pictures: list[np.ndarray]) -> dict[str, Any]:
    """Per-channel statistics of pictures scaled to [0, 1], each shaped (3, 1, 1) as LeRobot's."""
    pixels = np.concatenate([p.reshape(-1, 3) for p in pictures]).astype(np.float64) / 255.0
    flat = feature_stats(pixels)
    return {
        key: ([[[v]] for v in values] if key != "count" else [len(pictures)])
        for key, values in flat.items()
    }


def sample(count: int, every: int = STATS_PICTURES) -> set[int]:
    """Indices of the pictures of an episode of ``count`` frames sampled for its statistics."""
    return {int(i) for i in np.linspace(0, count - 1, min(count, every)).round()}


def _sampled(
    pictures: Iterable[np.ndarray], chosen: set[int], kept: list[np.ndarray]
) -> Iterator[np.ndarray]:
    """The pictures unchanged; those at ``chosen`` indices also appended to ``kept``."""
    for k, picture in enumerate(pictures):
        if k in chosen:
            kept.append(shrink(picture))
        yield picture


def write_videos(
    folder: AtomicFolder,
    rows: list[dict[str, Any]],
    video: FrameSource,
    fps: int | float,
    codec: str,
    path_template: str,
    chunks_size: int,
) -> dict[str, Any]:
    """One MP4 per episode; each episode row gets its video columns and its picture stats.

    Args:
        folder: The dataset being written.
        rows: The episode rows (``participant``, ``trial_id``, ``length``), updated in place.
        video: The pictures.
        fps: Frames per second [1/s].
        codec: The encoder (:func:`pick_codec`).
        path_template: LeRobot's ``video_path`` template.
        chunks_size: Files per chunk folder.

    Returns:
        The video feature's statistics over the sampled pictures of every episode.

    Raises:
        ExportError: If the source gives another number of pictures than frames.
    """
    everyone: list[np.ndarray] = []
    share = max(1, DATASET_PICTURES // max(1, len(rows)))  # pictures per episode, overall
    for ep, row in enumerate(rows):
        n = int(row["length"])
        kept: list[np.ndarray] = []
        pictures = video.frames(str(row["participant"]), str(row["trial_id"]), n)
        data, count = encode(_sampled(pictures, sample(n), kept), fps, codec)
        if count != n:
            raise ExportError(
                f"episode {ep} ({row['participant']}/{row['trial_id']}): the frame source gave "
                f"{count} pictures for {n} frames"
            )
        chunk, file = divmod(ep, chunks_size)
        path = path_template.format(video_key=VIDEO_KEY, chunk_index=chunk, file_index=file)
        folder.write_bytes(path, data)
        prefix = f"videos/{VIDEO_KEY}/"
        row[prefix + "chunk_index"], row[prefix + "file_index"] = chunk, file
        row[prefix + "from_timestamp"], row[prefix + "to_timestamp"] = 0.0, n / fps
        for key, value in image_stats(kept).items():
            row[f"stats/{VIDEO_KEY}/{key}"] = value
        everyone += kept[:: max(1, -(-len(kept) // share))]
    return image_stats(everyone)


def episode_video_columns(rows: list[dict[str, Any]]) -> dict[str, pa.Array]:
    """The episodes table's ``videos/...`` and video ``stats/...`` columns (none without video)."""
    columns: dict[str, pa.Array] = {}
    if not rows or f"videos/{VIDEO_KEY}/file_index" not in rows[0]:
        return columns
    for key in ("chunk_index", "file_index", "from_timestamp", "to_timestamp"):
        kind = pa.float64() if key.endswith("timestamp") else pa.int64()
        name = f"videos/{VIDEO_KEY}/{key}"
        columns[name] = pa.array([r[name] for r in rows], kind)
    cube = pa.list_(pa.list_(pa.list_(pa.float64())))
    for stat in ("min", "max", "mean", "std", *QUANTILES):
        name = f"stats/{VIDEO_KEY}/{stat}"
        columns[name] = pa.array([r[name] for r in rows], cube)
    name = f"stats/{VIDEO_KEY}/count"
    columns[name] = pa.array([r[name] for r in rows], pa.list_(pa.int64()))
    return columns
