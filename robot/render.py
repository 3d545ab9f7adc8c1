"""Headless pictures of a PyBullet scene, with optional trajectory overlays.

Pictures are drawn by PyBullet's TinyRenderer (CPU, no display needed). World
points are projected through the same view and projection matrices, so drawn
trajectories line up with the rendered geometry.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from robot._bullet import pb
from robot.errors import RobotError, ShapeError

PALETTE = (
    (0, 114, 178),
    (230, 159, 0),
    (0, 158, 115),
    (204, 121, 167),
    (86, 180, 233),
    (213, 94, 0),
)
"""Colour-blind safe colours (Okabe-Ito) for overlays, as RGB."""


@dataclass(frozen=True)
class Camera:
    """A camera looking at a target point.

    Attributes:
        target: Point looked at [m].
        distance: Distance from the target [m].
        yaw: Camera yaw [deg].
        pitch: Camera pitch [deg] (negative looks down).
        fov: Vertical field of view [deg].
        width: Image width [px].
        height: Image height [px].
    """

    target: tuple[float, float, float] = (0.38, 0.0, 0.15)
    distance: float = 1.9
    yaw: float = -150.0
    pitch: float = -40.0
    fov: float = 50.0
    width: int = 640
    height: int = 480

    @classmethod
    def top_down(cls, width: int = 640, height: int = 480) -> Camera:
        """A camera looking straight down on the table."""
        return cls(
            target=(0.40, 0.0, 0.0), distance=1.6, yaw=90.0, pitch=-89.9, width=width, height=height
        )

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """View and projection matrices (4x4, row-major numpy) for this camera."""
        view = pb.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=list(self.target),
            distance=self.distance,
            yaw=self.yaw,
            pitch=self.pitch,
            roll=0.0,
            upAxisIndex=2,
        )
        proj = pb.computeProjectionMatrixFOV(
            fov=self.fov, aspect=self.width / self.height, nearVal=0.05, farVal=5.0
        )
        # PyBullet returns column-major 16-tuples.
        return np.array(view).reshape(4, 4).T, np.array(proj).reshape(4, 4).T


def project(points: np.ndarray, camera: Camera) -> np.ndarray:
    """Pixel coordinates (N, 2) of world points (N, 3) in ``camera``'s image."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ShapeError(f"points: expected shape (N, 3), got {pts.shape}")
    view, proj = camera.matrices()
    homo = np.hstack([pts, np.ones((len(pts), 1))])
    clip = homo @ (proj @ view).T
    ndc = clip[:, :2] / clip[:, 3:4]
    u = (ndc[:, 0] + 1.0) / 2.0 * camera.width
    v = (1.0 - ndc[:, 1]) / 2.0 * camera.height
    return np.stack([u, v], axis=1)


def render(
    client: int,
    camera: Camera | None = None,
    trajectories: Sequence[np.ndarray] = (),
    labels: Sequence[str] = (),
    line_width: int = 3,
) -> np.ndarray:
    """Render an RGB picture of the scene in ``client``.

    Args:
        client: PyBullet physics client id.
        camera: Camera; a three-quarter view of the table when omitted.
        trajectories: World-frame polylines (each (N, 3) [m]) drawn over the picture.
        labels: Optional legend text, one per trajectory.
        line_width: Overlay line width [px].

    Returns:
        The picture as an (height, width, 3) uint8 array.
    """
    cam = camera or Camera()
    if not pb.isConnected(client):
        raise RobotError(f"render: PyBullet client {client} is not connected")
    view, proj = cam.matrices()
    _, _, rgba, _, _ = pb.getCameraImage(
        cam.width,
        cam.height,
        viewMatrix=view.T.flatten().tolist(),
        projectionMatrix=proj.T.flatten().tolist(),
        renderer=pb.ER_TINY_RENDERER,
        lightDirection=[-0.6, 0.4, 1.0],
        shadow=1,
        physicsClientId=client,
    )
    image = np.asarray(rgba, dtype=np.uint8).reshape(cam.height, cam.width, 4)[:, :, :3]
    if not trajectories:
        return image
    canvas = Image.fromarray(image)
    draw = ImageDraw.Draw(canvas)
    for k, traj in enumerate(trajectories):
        colour = PALETTE[k % len(PALETTE)]
        px = project(np.asarray(traj), cam)
        if len(px) >= 2:
            draw.line([tuple(p) for p in px], fill=colour, width=line_width, joint="curve")
        if len(px):
            x, y = px[-1]
            draw.ellipse([x - 4, y - 4, x + 4, y + 4], fill=colour)
        if k < len(labels):
            draw.rectangle([10, 10 + 18 * k, 24, 24 + 18 * k], fill=colour)
            draw.text((30, 10 + 18 * k), labels[k], fill=(20, 20, 20))
    return np.asarray(canvas)


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an RGB image to ``path`` as PNG (parent folders are created)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.asarray(image, dtype=np.uint8)).save(out, format="PNG")
    return out


def save_gif(frames: Sequence[np.ndarray], path: str | Path, fps: float = 10.0) -> Path:
    """Write RGB frames as an animated GIF (looping) to ``path``.

    Args:
        frames: Pictures of equal size, each (height, width, 3) uint8.
        path: Output file; parent folders are created.
        fps: Frames per second [1/s].
    """
    if not frames:
        raise RobotError("save_gif: no frames to write")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    images[0].save(
        out,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000 / fps),
        loop=0,
    )
    return out
