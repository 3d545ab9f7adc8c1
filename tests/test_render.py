import numpy as np
import pybullet as pb
import pytest

from robot.errors import ShapeError
from robot.render import Camera, project, render, save_png
from robot.scene import Scene


def _marker(scene: Scene, position: tuple[float, float, float], rgba: list[float]) -> int:
    vis = pb.createVisualShape(
        pb.GEOM_SPHERE, radius=0.02, rgbaColor=rgba, physicsClientId=scene.client
    )
    return pb.createMultiBody(
        0.0, -1, vis, basePosition=list(position), physicsClientId=scene.client
    )


def test_projected_points_land_on_the_rendered_geometry() -> None:
    # A fresh scene: markers are extra bodies that a saved state does not know.
    with Scene() as scene:
        camera = Camera(width=320, height=240)
        spots = [(0.45, 0.30, 0.30), (0.60, -0.10, 0.40), (0.30, -0.45, 0.25)]
        for spot in spots:
            _marker(scene, spot, [1.0, 0.0, 1.0, 1.0])  # magenta: nowhere else in the scene
        image = render(scene.client, camera).astype(int)
        for u, v in project(np.array(spots), camera):
            r, g, b = image[int(round(v)), int(round(u))]
            assert r > 150 and b > 150 and g < 90, (u, v, (r, g, b))


def test_render_draws_trajectories_in_their_colours(scene: Scene) -> None:
    camera = Camera(width=320, height=240)
    plain = render(scene.client, camera)
    line = np.linspace([0.3, -0.3, 0.05], [0.5, 0.3, 0.05], 30)
    drawn = render(scene.client, camera, trajectories=[line], labels=["path"])
    assert plain.shape == drawn.shape == (240, 320, 3) and plain.dtype == np.uint8
    changed = np.any(plain != drawn, axis=2)
    mid = project(line[15:16], camera)[0]
    assert changed[int(mid[1]), int(mid[0])]
    assert 100 < changed.sum() < 0.1 * changed.size  # a line and a legend, not a repaint


def test_save_png_round_trips(tmp_path, scene: Scene) -> None:
    from PIL import Image

    image = render(scene.client, Camera.top_down(160, 120))
    path = save_png(image, tmp_path / "sub" / "top.png")
    np.testing.assert_array_equal(np.asarray(Image.open(path).convert("RGB")), image)


def test_project_rejects_wrong_shapes() -> None:
    with pytest.raises(ShapeError, match=r"\(N, 3\)"):
        project(np.zeros((4, 2)), Camera())
