"""The participant's view: screen points through the GUI camera, the seat camera in the scene
config, the display's texts, the practice phase in recordings and the analysis, and (on a
private Xvfb) a screenshot of the window that shows the seat view and the instruction."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from support.whole_runs import IN_CI
from support.xvfb import start_xvfb, stop_xvfb

from analysis.load import load
from robot.errors import SceneConfigError
from robot.layout import SceneConfig, SeatView
from robot.render import Camera, project
from robot.view import WINDOW, ScreenAnchor, gui_projection, unproject, view_matrix
from study.protocol import parse_protocol
from study.run import run
from study.trial.display import instruction
from study.trial.tasks import get_task

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("depth", [0.3, 1.0, 2.5])
def test_screen_points_project_back_where_they_were_put(depth: float) -> None:
    view = SeatView()
    width, height = 1280, 720
    ndc = np.array([[-0.95, 0.84], [0.0, 0.0], [0.45, -0.86], [0.9, 0.9]])
    world = unproject(view_matrix(view), gui_projection(width, height), ndc, depth)
    # an independent path: render.Camera's own matrices with the GUI's field of view
    camera = Camera(
        target=view.target,
        distance=view.distance,
        yaw=view.yaw,
        pitch=view.pitch,
        fov=90.0,
        width=width,
        height=height,
    )
    pixels = project(world, camera)
    expected = np.stack([(ndc[:, 0] + 1) / 2 * width, (1 - ndc[:, 1]) / 2 * height], axis=1)
    np.testing.assert_allclose(pixels, expected, atol=1e-3)  # float32 matrices
    view_m = view_matrix(view)
    eye = -view_m[:3, :3].T @ view_m[:3, 3]
    forward = -view_m[2, :3]
    np.testing.assert_allclose((world - eye) @ forward, depth, rtol=1e-5)


def test_an_anchor_pixel_and_its_normalized_point_agree() -> None:
    anchor = ScreenAnchor(SeatView(), 1280, 720)
    np.testing.assert_allclose(anchor.pixel(640, 360), anchor.point(0.0, 0.0), atol=1e-12)
    np.testing.assert_allclose(anchor.pixel(0, 0), anchor.point(-1.0, 1.0), atol=1e-12)


def test_the_seat_camera_comes_from_the_scene_config_and_bad_values_are_refused() -> None:
    cfg = SceneConfig.from_mapping({"view": {"distance": 2.0, "target": [0.5, 0.1, 0.0]}})
    assert cfg.view.distance == 2.0 and cfg.view.target == (0.5, 0.1, 0.0)
    assert cfg.view.yaw == SeatView().yaw
    with pytest.raises(SceneConfigError, match=r"scene\.view\.distance"):
        SceneConfig.from_mapping({"view": {"distance": 0}})
    with pytest.raises(SceneConfigError, match="unknown keys"):
        SceneConfig.from_mapping({"view": {"dist": 1}})
    with pytest.raises(SceneConfigError, match="pitch"):
        SeatView(pitch=-90.0)


@pytest.mark.parametrize(
    ("task", "text"),
    [("cup", "Reach the cup"), ("soup_can", "Reach the soup can"), ("drawer", "Open the drawer")],
)
def test_the_instruction_names_the_task(task: str, text: str) -> None:
    assert instruction(get_task(task)) == text


PRACTICE = {
    "study": "practice-test",
    "version": "1",
    "participants": {"simulated": {"count": 1, "sigma": 0.0}},
    "display": {"show_beta": True},
    "phases": [
        {"name": "try", "kind": "practice", "tasks": ["tape"], "conditions": ["noassist"]},
        {"name": "go", "tasks": ["tape"], "conditions": ["noassist"]},
    ],
}


def test_practice_trials_are_recorded_marked_and_left_out_of_the_analysis(tmp_path: Path) -> None:
    spec = {**PRACTICE, "phases": [{**p, "trials_per_task": 1} for p in PRACTICE["phases"]]}
    protocol = parse_protocol(spec)
    folder = run(protocol, tmp_path / "run", participants=1, workers=1, seed=3)
    trials = pd.read_parquet(folder / "trials.parquet")
    assert list(trials["phase"]) == ["try", "go"]
    assert list(trials["practice"]) == [True, False]
    assert "achieved_hz" not in trials.columns  # unpaced: no rate recorded
    recorded = load(folder)
    assert list(recorded.trials["phase"]) == ["go"]  # practice left out of the analysis
    assert list(recorded.all_trials["included"]) == [False, True]
    meta = json.loads((folder / "meta.json").read_text())
    assert meta["protocol"]["display"] == {"show_beta": True}
    assert meta["protocol"]["phases"][0]["kind"] == "practice"


# ----------------------------------------------------------------------------- the window
def _grab(display: str) -> np.ndarray:
    from PIL import ImageGrab

    shot = ImageGrab.grab(xdisplay=display)
    return np.asarray(shot.convert("RGB"))[: WINDOW[1], : WINDOW[0]]


def _looks(image: np.ndarray) -> dict[str, float]:
    """What the window shows, as shares of its pixels.

    ``left_white``: preview-panel white in the left quarter; ``table``: the
    table's beige (PyBullet's default window shows almost none of it, 5 m away);
    ``sky_top_left``: the scene's background in the instruction's corner (the
    default window has its preview panels there); ``ink``: dark text pixels there.
    Calibrated on screenshots of the window before and after the participant view:
    before 0.74 / 0.00 / 0.23 / 1024, after 0.00 / 0.07 / 0.92 / 1489.
    """
    h, w, _ = image.shape
    px = image.astype(int)
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    white = np.all(px >= 245, axis=2)
    table = (r >= 185) & (r <= 225) & (g >= 180) & (g <= 220) & (b >= 160) & (b <= 205)
    table &= r - b >= 8
    sky = np.all(np.abs(px - px[h // 2, 4]) <= 14, axis=2)  # the background at the left edge
    corner = (slice(0, int(0.12 * h)), slice(0, int(0.35 * w)))
    return {
        "left_white": float(white[:, : w // 4].mean()),
        "table": float(table.mean()),
        "sky_top_left": float(sky[corner].mean()),
        "ink": float(np.all(px[corner] < 90, axis=2).sum()),
    }


def _good(look: dict[str, float]) -> bool:
    return (
        look["left_white"] < 0.05
        and look["table"] > 0.04
        and look["sky_top_left"] > 0.6
        and look["ink"] > 200
    )


def test_the_window_shows_the_seat_view_and_the_instruction(tmp_path: Path) -> None:
    binary = shutil.which("Xvfb")
    if binary is None:
        if IN_CI:
            pytest.fail("Xvfb is missing in CI: .ci/run must install Debian's xvfb")
        pytest.skip("the window test needs Xvfb")
    proc, display, pipe = start_xvfb(binary)
    env = {**os.environ, "DISPLAY": display, "PYTHONPATH": str(REPO)}
    command = [sys.executable, "-m", "study.cli", "trial", "--task", "cup", "--gui"]
    trial = subprocess.Popen(
        [*command, "--input", "keyboard", "--countdown", "0"],
        cwd=REPO,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    look: dict[str, float] = {}
    try:
        deadline = time.monotonic() + 90.0  # software rendering on a busy machine is slow
        while time.monotonic() < deadline and trial.poll() is None:
            time.sleep(1.0)
            image = _grab(display)
            look = _looks(image)
            if _good(look):
                break
    finally:
        trial.kill()
        trial.wait()
        stop_xvfb(proc, pipe)
    assert look, "the window never showed"
    assert look["left_white"] < 0.05, look  # no preview panels down the left quarter
    assert look["table"] > 0.04, look  # the seat camera frames the table
    assert look["sky_top_left"] > 0.6, look  # the instruction's corner shows the scene...
    assert look["ink"] > 200, look  # ...with the instruction written in it
