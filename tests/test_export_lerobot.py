"""The export read by LeRobot's own loader (the optional ``lerobot`` extra; skipped without it).

Written against LeRobot's documented v3.0 format: ``LeRobotDataset(repo_id,
root=...)`` opens a local folder, ``meta.stats`` holds ``meta/stats.json``
as arrays, and the normaliser's ``QUANTILES`` mode maps ``q01``/``q99`` to
-1/+1.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from support.export_run import SCHEMA_TRIALS, write_schema_run

from analysis.export import export_lerobot, task_sentence
from analysis.export.stats import QUANTILES

lerobot_dataset = pytest.importorskip(
    "lerobot.datasets.lerobot_dataset",
    reason="lerobot is not installed (pip install -e '.[lerobot]')",
)


@pytest.fixture()
def dataset(tmp_path: Path):
    summary = export_lerobot(write_schema_run(tmp_path / "run"), tmp_path / "ds")
    return summary, lerobot_dataset.LeRobotDataset("sari/schema", root=summary.folder)


def test_lerobot_opens_the_export_with_every_episode_and_frame(dataset):
    summary, ds = dataset
    assert ds.num_episodes == summary.episodes and ds.num_frames == summary.frames
    last = ds[len(ds) - 1]
    assert last["task"] == task_sentence(SCHEMA_TRIALS[-1][2])


def test_lerobot_reads_the_quantiles_it_normalises_with(dataset):
    summary, ds = dataset
    written = json.loads((summary.folder / "meta" / "stats.json").read_text())
    for key in QUANTILES:
        np.testing.assert_allclose(
            np.asarray(ds.meta.stats["action"][key], dtype=float),
            written["action"][key],
            rtol=1e-6,
        )


def test_lerobots_quantile_normaliser_maps_q01_and_q99_to_minus_one_and_one(dataset):
    torch = pytest.importorskip("torch")
    from lerobot.configs.types import FeatureType, NormalizationMode, PolicyFeature
    from lerobot.processor import NormalizerProcessorStep, TransitionKey

    _, ds = dataset
    width = len(ds.meta.stats["action"]["q01"])
    step = NormalizerProcessorStep(
        features={"action": PolicyFeature(type=FeatureType.ACTION, shape=(width,))},
        norm_map={FeatureType.ACTION: NormalizationMode.QUANTILES},
        stats=ds.meta.stats,
    )
    q01 = torch.as_tensor(np.asarray(ds.meta.stats["action"]["q01"]), dtype=torch.float32)
    q99 = torch.as_tensor(np.asarray(ds.meta.stats["action"]["q99"]), dtype=torch.float32)
    out = step({TransitionKey.ACTION: torch.stack([q01, q99])})[TransitionKey.ACTION]
    np.testing.assert_allclose(out.numpy(), [[-1.0] * width, [1.0] * width], atol=1e-4)
