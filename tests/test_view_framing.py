"""The seat camera frames the workspace; the target's pointer stands above the target."""

from __future__ import annotations

import numpy as np
import pytest

from robot.layout import SceneConfig, SeatView
from robot.scene import Scene
from robot.view import WINDOW, gui_projection, view_matrix
from study.trial.display import MARKER_GAP, MARKER_HEIGHT, marker_line

OBJECTS = ("notepad", "tape", "soup_can", "cup", "glass", "cabinet")
TARGETS = ("notepad", "tape", "soup_can", "cup", "glass")


@pytest.fixture(scope="module")
def workspace() -> np.ndarray:
    """The default layout's object positions and targets, and the hand at home [m]."""
    with Scene(SceneConfig()) as scene:
        points = [scene.pose(name)[0] for name in OBJECTS]
        points += [scene.target(name) for name in TARGETS]
        points.append(scene.home_ee)
    return np.array(points)


def _screen(view: SeatView, points: np.ndarray) -> np.ndarray:
    """Normalized screen coordinates of world points through the GUI's matrices."""
    clip = (
        np.hstack([points, np.ones((len(points), 1))])
        @ (gui_projection(*WINDOW) @ view_matrix(view)).T
    )
    assert np.all(clip[:, 3] > 0), "a point is behind the camera"
    return clip[:, :2] / clip[:, 3:4]


def test_the_seat_camera_looks_at_a_point_inside_the_workspace(workspace: np.ndarray) -> None:
    target = np.array(SeatView().target)
    lo, hi = workspace.min(axis=0), workspace.max(axis=0)
    assert np.all(target[:2] >= lo[:2]) and np.all(target[:2] <= hi[:2]), (target, lo, hi)
    cfg = SceneConfig()
    assert cfg.table_x[0] <= target[0] <= cfg.table_x[1]
    assert cfg.table_y[0] <= target[1] <= cfg.table_y[1]


def test_every_object_is_on_screen_and_the_workspace_fills_the_windows_middle(
    workspace: np.ndarray,
) -> None:
    ndc = _screen(SeatView(), workspace)
    # inside the window, clear of the instruction (top) and the keys (bottom)
    assert np.all(np.abs(ndc[:, 0]) < 0.9), ndc
    assert np.all((ndc[:, 1] > -0.8) & (ndc[:, 1] < 0.7)), ndc
    span = ndc.max(axis=0) - ndc.min(axis=0)  # of 2 (the whole window)
    before = _screen(SeatView(distance=1.6, pitch=-45.0, target=(0.42, 0.0, 0.05)), workspace)
    span_before = before.max(axis=0) - before.min(axis=0)
    assert span[1] / 2 > 0.3, span  # the objects spread over a third of the height
    assert np.all(span > 1.4 * span_before), (span, span_before)  # 0.48, 0.63 against 0.33, 0.42


def test_the_pointer_stands_straight_above_the_target() -> None:
    target = (0.5, -0.1, 0.15)
    top, end = marker_line(target)
    assert end == (0.5, -0.1, 0.15 + MARKER_GAP)  # just above the target point
    assert top == (0.5, -0.1, 0.15 + MARKER_GAP + MARKER_HEIGHT)  # straight above it
