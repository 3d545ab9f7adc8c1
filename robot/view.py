"""The participant's view in the GUI window: panels off, the seat camera, points on the screen.

PyBullet opens its debug window with a parameter panel, three "synthetic camera"
previews (RGB, depth, segmentation) and a camera 5 m from the origin. A person
at the joystick needs none of that: :func:`apply_seat_view` turns the panels,
the previews and PyBullet's own keyboard shortcuts off (so the participant's
keys cannot switch wireframe or shadows on) and puts the camera at the
participant's seat (:class:`~robot.layout.SeatView`).

PyBullet's debug text lives in the world, not on the screen. :class:`ScreenAnchor`
turns a point of the screen (normalized coordinates, -1 left/bottom to +1
right/top) into the world point at a fixed depth in front of the seat camera,
through the GUI's own view and projection matrices, so text placed there stays
where it was put while that camera does not move. :class:`CameraToggle` lets the
experimenter switch to a free camera (mouse, panels on) and back with one key;
the seat camera is put back whenever it was moved in seat mode.
"""

from __future__ import annotations

import numpy as np

from robot._bullet import WINDOW, pb
from robot.errors import RobotError, ShapeError
from robot.layout import SeatView

FREE_CAMERA_KEY = ord("c")
"""Key that switches between the seat camera and a free camera (for the experimenter)."""

GUI_FOV_DEG = 90.0
"""Vertical field of view of PyBullet's GUI camera [deg] (its projection has tan(fov/2) = 1)."""

_PREVIEWS = (
    pb.COV_ENABLE_RGB_BUFFER_PREVIEW,
    pb.COV_ENABLE_DEPTH_BUFFER_PREVIEW,
    pb.COV_ENABLE_SEGMENTATION_MARK_PREVIEW,
)


def view_matrix(view: SeatView) -> np.ndarray:
    """The seat camera's view matrix (4x4, row-major), as the GUI computes it."""
    flat = pb.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=list(view.target),
        distance=view.distance,
        yaw=view.yaw,
        pitch=view.pitch,
        roll=0.0,
        upAxisIndex=2,
    )
    return np.array(flat, dtype=float).reshape(4, 4).T


def gui_projection(width: int, height: int) -> np.ndarray:
    """The projection matrix (4x4, row-major) of the GUI camera for a window of this size [px]."""
    if width <= 0 or height <= 0:
        raise RobotError(f"window size must be positive, got {width}x{height} px")
    flat = pb.computeProjectionMatrixFOV(
        fov=GUI_FOV_DEG, aspect=width / height, nearVal=0.01, farVal=1000.0
    )
    return np.array(flat, dtype=float).reshape(4, 4).T


def unproject(view: np.ndarray, proj: np.ndarray, ndc: np.ndarray, depth: float) -> np.ndarray:
    """World points that appear at normalized screen coordinates, ``depth`` in front of the camera.

    Args:
        view: View matrix (4x4, row-major).
        proj: Projection matrix (4x4, row-major).
        ndc: Screen points (N, 2), x from -1 (left) to 1 (right), y from -1 (bottom) to 1 (top).
        depth: Distance in front of the camera along its axis [m].

    Returns:
        World points (N, 3) [m]; projected through ``proj @ view`` they land on ``ndc``.
    """
    pts = np.atleast_2d(np.asarray(ndc, dtype=float))
    if pts.shape[1] != 2:
        raise ShapeError(f"ndc: expected shape (N, 2), got {pts.shape}")
    if not depth > 0:
        raise RobotError(f"depth must be > 0 m, got {depth}")
    inverse = np.linalg.inv(proj @ view)
    ones = np.ones((len(pts), 1))
    near = np.hstack([pts, -ones, ones]) @ inverse.T
    far = np.hstack([pts, 0.5 * ones, ones]) @ inverse.T
    near = near[:, :3] / near[:, 3:4]
    far = far[:, :3] / far[:, 3:4]
    rotation = view[:3, :3]
    eye = -rotation.T @ view[:3, 3]
    forward = -rotation[2]
    direction = far - near
    along = direction @ forward
    return eye + direction * (depth / along)[:, None]


class ScreenAnchor:
    """World points for places on the screen, in front of the seat camera.

    Args:
        view: The seat camera.
        width: Window width [px].
        height: Window height [px].
        depth: How far in front of the camera the points lie [m] (in front of the
            table, so that nothing of the scene hides them).
    """

    def __init__(self, view: SeatView, width: int, height: int, depth: float = 0.3) -> None:
        self.view = view
        self.width, self.height = int(width), int(height)
        self.depth = float(depth)
        self._view = view_matrix(view)
        self._proj = gui_projection(self.width, self.height)

    def point(self, x: float, y: float) -> tuple[float, float, float]:
        """The world point [m] shown at screen point (x, y) (normalized, see :func:`unproject`)."""
        p = unproject(self._view, self._proj, np.array([[x, y]]), self.depth)[0]
        return float(p[0]), float(p[1]), float(p[2])

    def pixel(self, u: float, v: float) -> tuple[float, float, float]:
        """The world point [m] shown at pixel (u, v) from the window's top left."""
        return self.point(2.0 * u / self.width - 1.0, 1.0 - 2.0 * v / self.height)

    @property
    def scale(self) -> float:
        """World size [m] of one pixel at the anchor's depth."""
        return 2.0 * self.depth * float(np.tan(np.radians(GUI_FOV_DEG) / 2.0)) / self.height


def window_size(client: int) -> tuple[int, int]:
    """The GUI window's size [px] as PyBullet reports it."""
    info = pb.getDebugVisualizerCamera(physicsClientId=client)
    return int(info[0]), int(info[1])


def apply_seat_view(client: int, view: SeatView) -> None:
    """Panels, previews and PyBullet's keyboard shortcuts off; the camera at the seat."""
    pb.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0, physicsClientId=client)
    for flag in _PREVIEWS:
        pb.configureDebugVisualizer(flag, 0, physicsClientId=client)
    pb.configureDebugVisualizer(pb.COV_ENABLE_KEYBOARD_SHORTCUTS, 0, physicsClientId=client)
    set_camera(client, view)


def set_camera(client: int, view: SeatView) -> None:
    """Put the GUI camera at ``view``."""
    pb.resetDebugVisualizerCamera(
        cameraDistance=view.distance,
        cameraYaw=view.yaw,
        cameraPitch=view.pitch,
        cameraTargetPosition=list(view.target),
        physicsClientId=client,
    )


def camera_moved(client: int, view: SeatView, tolerance: float = 1e-3) -> bool:
    """Whether the GUI camera is somewhere else than ``view`` (e.g. moved with the mouse)."""
    info = pb.getDebugVisualizerCamera(physicsClientId=client)
    yaw, pitch, distance, target = info[8], info[9], info[10], info[11]
    now = np.array([yaw, pitch, distance, *target])
    seat = np.array([view.yaw, view.pitch, view.distance, *view.target])
    return bool(np.any(np.abs(now - seat) > tolerance * np.maximum(1.0, np.abs(seat))))


class CameraToggle:
    """The seat camera, kept in place, or a free one: :data:`FREE_CAMERA_KEY` switches.

    Args:
        client: The GUI client.
        view: The seat camera.
    """

    def __init__(self, client: int, view: SeatView) -> None:
        self.client = int(client)
        self.view = view
        self.free = False
        self._held = False

    def poll(self, events: dict[int, int]) -> bool:
        """Switch on a new press of the key in ``events`` (PyBullet's key states); True if it did.

        A press counts once however many polls see it held, and also when another
        reader of the keyboard took its "triggered" flag first.
        """
        state = events.get(FREE_CAMERA_KEY, 0)
        down = bool(state & (pb.KEY_IS_DOWN | pb.KEY_WAS_TRIGGERED))
        pressed = down and not self._held
        self._held = bool(state & pb.KEY_IS_DOWN)
        if pressed:
            self.free = not self.free
            pb.configureDebugVisualizer(
                pb.COV_ENABLE_GUI, int(self.free), physicsClientId=self.client
            )
            if not self.free:
                set_camera(self.client, self.view)
        return pressed

    def hold_seat(self) -> None:
        """In seat mode, put the camera back if it was moved."""
        if not self.free and camera_moved(self.client, self.view):
            set_camera(self.client, self.view)


__all__ = [
    "FREE_CAMERA_KEY",
    "GUI_FOV_DEG",
    "WINDOW",
    "CameraToggle",
    "ScreenAnchor",
    "apply_seat_view",
    "camera_moved",
    "gui_projection",
    "set_camera",
    "unproject",
    "view_matrix",
    "window_size",
]
