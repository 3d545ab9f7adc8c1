"""``sari replay``: a recorded trial posed again, one annotated picture per shown step."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from support.export_run import SCHEMA_TRIALS, write_schema_run

from robot.render import Camera, render
from study.cli import main
from study.errors import UsageError
from study.replay import Replayer, load_trial
from study.replay.player import BANNER_HEIGHT

SMALL = Camera(width=200, height=150)


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    return write_schema_run(tmp_path_factory.mktemp("replay") / "run")


def test_a_replay_poses_the_recorded_joint_positions_and_writes_the_caption(run_folder, scene):
    trial = load_trial(run_folder, "learn-001", "P1")  # the drawer, grasped from step 4 on
    replayer = Replayer(scene, trial)
    frames = list(replayer.frames(fps=50.0, camera=SMALL))  # every step at 50 Hz
    assert len(frames) == len(trial.steps) == SCHEMA_TRIALS[1][4]
    replayer.pose(len(trial.steps) - 1)
    np.testing.assert_allclose(scene.panda.q, trial.column("q")[-1], atol=1e-9)
    assert scene.part("drawer").achieved() > 0.1  # progress 1 at the end: the drawer is pulled open
    blank = render(scene.client, SMALL)
    banner = frames[-1][:BANNER_HEIGHT].astype(int)
    assert np.abs(banner - blank[:BANNER_HEIGHT]).sum() > 0
    dark = (banner.sum(axis=2) < 300).sum()
    assert dark > 50  # text drawn on the white band
    assert np.abs(frames[0][:BANNER_HEIGHT].astype(int) - banner).sum() > 0  # beta, t changed


def test_a_grasped_glass_follows_the_hand(run_folder, scene):
    trial = load_trial(run_folder, "learn-000", "P2")
    replayer = Replayer(scene, trial)
    k0 = int(np.argmax(trial.column("grasped")))
    replayer.pose(k0)
    offset = scene.pose("glass")[0] - trial.column("ee")[k0]
    replayer.pose(len(trial.steps) - 1)
    np.testing.assert_allclose(scene.pose("glass")[0], trial.column("ee")[-1] + offset, atol=1e-9)


def test_sari_replay_writes_a_gif_of_every_other_step_and_the_last(run_folder, tmp_path):
    out = tmp_path / "t.gif"
    code = main(
        [
            "replay",
            str(run_folder),
            "--participant",
            "P1",
            "--trial",
            "learn-000",
            "--gif",
            str(out),
            "--fps",
            "25",
        ]
    )
    assert code == 0
    assert Image.open(out).n_frames == 7  # 12 steps: every other one, and the last


@pytest.mark.parametrize(
    ("trial", "participant", "message"),
    [
        ("learn-009", None, "no trial 'learn-009'"),
        ("learn-000", None, "choose with --participant"),
        ("learn-002", "P1", "no steps to replay"),
        ("learn-000", "P9", "no participant 'P9'"),
    ],
)
def test_a_trial_that_cannot_be_replayed_is_named(run_folder, trial, participant, message):
    with pytest.raises(UsageError, match=message):
        load_trial(run_folder, trial, participant)


def test_replay_wants_exactly_one_of_gif_and_gui(run_folder):
    assert main(["replay", str(run_folder), "--trial", "learn-000", "--participant", "P1"]) == 2
