"""A run that fails part-way leaves a folder that resume finishes once the cause is fixed."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from study.protocol import load_protocol, with_overrides
from study.run.messages import StoreSink
from study.run.runner import RunFailed, resume, run
from study.store import RunReader

TRAIN = {"sari": {"steps": 20, "disc_steps": 5, "warm_steps": 5}}


def _tiny():  # type: ignore[no-untyped-def]
    """smoke.yaml cut down: a demo of one known task, then one new task with retraining."""
    base = load_protocol("protocols/smoke.yaml")
    phases = [p.model_dump() for p in base.phases]
    demos = {**phases[0], "tasks": ["notepad"]}
    learn = {**phases[2], "tasks": ["cup"], "requires": ["known_demos"], "retrain_every": 1}
    return with_overrides(
        base, phases=[demos, learn], analysis=None, **{"participants.simulated.count": 1}
    )


def _trials(folder: Path) -> pd.DataFrame:
    trials = pd.read_parquet(folder / "trials.parquet")
    return trials.drop(columns=[c for c in trials.columns if c.startswith("wall_")])


def test_a_failed_run_resumes_to_the_data_of_an_uninterrupted_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    tiny = _tiny()
    whole = run(tiny, tmp_path / "whole", train=TRAIN, progress=False)

    def disk_full(*args: object, **kwargs: object) -> None:
        raise OSError("No space left on device")

    with monkeypatch.context() as patch:
        patch.setattr(StoreSink, "save_model", disk_full)  # the cause: a model cannot be saved
        with pytest.raises(RunFailed, match="sari resume"):
            run(tiny, tmp_path / "failed", train=TRAIN, progress=False)
    recorded = len(RunReader.open(tmp_path / "failed").done())
    assert 0 < recorded < tiny.trials_per_participant  # the demos, before the first model
    resume(tmp_path / "failed", progress=False)  # the cause fixed
    pd.testing.assert_frame_equal(_trials(tmp_path / "failed"), _trials(whole))
