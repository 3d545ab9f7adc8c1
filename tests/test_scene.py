import dataclasses

import numpy as np
import pytest

from robot.command import SafeCommand
from robot.errors import RobotError, SceneConfigError
from robot.scene import OBJECTS, Placement, Scene, SceneConfig


def _snapshot(scene: Scene) -> dict[str, object]:
    snap: dict[str, object] = {
        "q": scene.panda.q,
        "dq": scene.panda.dq,
        "drawer": scene.part("drawer").achieved(),
    }
    for name in OBJECTS:
        pos, orn = scene.pose(name)
        snap[name] = np.concatenate([pos, orn])
    snap["ee"] = scene.panda.point("ee")
    return snap


def _drive_to(scene: Scene, target: np.ndarray, steps: int = 400, tol: float = 0.005) -> bool:
    panda = scene.panda
    for _ in range(steps):
        err = target - panda.point("ee")
        if np.linalg.norm(err) < tol:
            return True
        v = 2.0 * err
        v *= min(1.0, 0.2 / max(np.linalg.norm(v), 1e-9))
        a = panda.cartesian_to_joint(v, posture_gain=1.0, orientation=panda.home_orientation)
        panda.apply(SafeCommand.unfiltered(panda, a))
    return False


def test_every_task_target_is_reached_by_a_cartesian_controller(fresh_scene: Scene) -> None:
    for name in ("notepad", "tape", "soup_can", "cup", "glass", "drawer"):
        fresh_scene.reset()
        assert _drive_to(fresh_scene, fresh_scene.target(name)), name


def test_drawer_opens_when_its_handle_is_pulled(fresh_scene: Scene) -> None:
    scene = fresh_scene
    handle = scene.target("drawer")
    assert _drive_to(
        scene, handle + np.array([0.0, 0.0, 0.05]) + 0.08 * scene.part("drawer").direction()
    )
    assert _drive_to(scene, handle)
    scene.grasp("drawer")
    assert scene.panda.attached
    assert _drive_to(scene, handle + 0.15 * scene.part("drawer").direction(), tol=0.01)
    assert scene.part("drawer").achieved() == pytest.approx(0.15, abs=0.015)
    # the handle follows the hand along the drawer axis
    np.testing.assert_allclose(
        scene.part("drawer").reach_point(), scene.panda.point("ee"), atol=0.02
    )


def test_a_closed_drawer_stays_closed_when_the_hand_only_touches_it(fresh_scene: Scene) -> None:
    scene = fresh_scene
    assert _drive_to(scene, scene.target("drawer"))
    assert _drive_to(
        scene, scene.target("drawer") + 0.12 * scene.part("drawer").direction(), tol=0.01
    )
    assert scene.part("drawer").achieved() < 0.005  # not grasped: nothing pulls it


def test_glass_lifts_with_the_hand_once_grasped(fresh_scene: Scene) -> None:
    scene = fresh_scene
    assert scene.part("glass").achieved() == pytest.approx(0.0, abs=1e-3)
    assert _drive_to(scene, scene.target("glass"))
    scene.grasp("glass")
    assert _drive_to(scene, scene.target("glass") + np.array([0.0, 0.0, 0.10]))
    assert scene.part("glass").achieved() == pytest.approx(0.10, abs=0.01)
    scene.release()
    assert not scene.panda.attached


def test_reset_restores_the_initial_state_exactly(fresh_scene: Scene) -> None:
    scene = fresh_scene
    initial = _snapshot(scene)
    # move everything: lift the glass, open the drawer
    _drive_to(scene, scene.target("glass"))
    scene.grasp("glass")
    _drive_to(scene, scene.target("glass") + np.array([0.0, 0.0, 0.1]))
    scene.release()
    _drive_to(scene, scene.target("drawer"))
    scene.grasp("drawer")
    _drive_to(scene, scene.target("drawer") + 0.1 * scene.part("drawer").direction())
    moved = _snapshot(scene)
    assert not np.allclose(moved["q"], initial["q"])  # type: ignore[arg-type]
    assert moved["drawer"] > 0.05  # type: ignore[operator]
    scene.reset()
    after = _snapshot(scene)
    assert not scene.panda.attached
    for key, value in initial.items():
        np.testing.assert_array_equal(after[key], value, err_msg=key)
    # and the physics behaves the same after a reset: one identical step
    scene.panda.apply(SafeCommand.unfiltered(scene.panda, np.full(7, 0.1)))
    first = scene.panda.q
    scene.reset()
    scene.panda.apply(SafeCommand.unfiltered(scene.panda, np.full(7, 0.1)))
    np.testing.assert_array_equal(scene.panda.q, first)


def test_unknown_names_list_the_known_ones(scene: Scene) -> None:
    with pytest.raises(RobotError, match="known: notepad, tape"):
        scene.target("fridge")
    with pytest.raises(RobotError, match="graspable: drawer, glass"):
        scene.grasp("cup")


BAD_CONFIGS = [
    ({"cup": Placement(0.50, -0.08)}, "soup_can and cup overlap"),
    ({"notepad": Placement(1.2, 0.0)}, "notepad is not entirely on the table"),
    ({"tape": Placement(0.95, 0.70)}, "target of tape .* is not reachable"),
    ({"cup": Placement(0.05, 0.0)}, "cup overlaps the robot base"),
    ({"path_separation": 0.2}, "lies within 0.2 m of the path from home to"),
    ({"cup": Placement(0.50, -0.36)}, "cup and drawer sweep overlap"),
]


@pytest.mark.parametrize(("change", "message"), BAD_CONFIGS)
def test_a_bad_layout_is_refused_at_load(change: dict[str, object], message: str) -> None:
    config = dataclasses.replace(SceneConfig(), **change)  # type: ignore[arg-type]
    with pytest.raises(SceneConfigError, match=message):
        Scene(config).close()


def test_config_from_plain_data_round_trips_and_rejects_unknown_keys() -> None:
    cfg = SceneConfig.from_mapping({"cup": {"x": 0.25, "y": -0.5}, "clearance": 0.03})
    assert cfg.cup == Placement(0.25, -0.5) and cfg.clearance == 0.03
    with pytest.raises(SceneConfigError, match="unknown scene keys \\['fridge'\\]"):
        SceneConfig.from_mapping({"fridge": {"x": 0.1, "y": 0.1}})
    with pytest.raises(SceneConfigError, match="scene.cup"):
        SceneConfig.from_mapping({"cup": {"x": 0.25}})


def test_goal_configurations_put_the_hand_on_each_target(scene: Scene) -> None:
    """The authors' simulated human leads towards these (study.experiments.recognition)."""
    for name in ("notepad", "tape", "soup_can", "cup", "glass", "drawer"):
        q = scene.goal_configuration(name)
        assert scene.panda.limits.contains(q, margin=0.02)
        np.testing.assert_allclose(scene.panda.forward_kinematics(q), scene.target(name), atol=0.01)
    with pytest.raises(RobotError, match="no target 'fridge'"):
        scene.goal_configuration("fridge")


def test_each_task_part_answers_for_its_kind(fresh_scene: Scene) -> None:
    drawer, glass, cup = (fresh_scene.part(n) for n in ("drawer", "glass", "cup"))
    assert (drawer.kind, glass.kind, cup.kind) == ("drawer", "glass", "reach")
    np.testing.assert_array_equal(cup.reach_point(), fresh_scene.target("cup"))
    np.testing.assert_array_equal(drawer.target(), fresh_scene.target("drawer"))
    assert drawer.achieved() == pytest.approx(0.0, abs=1e-9) and cup.achieved() == 0.0
    np.testing.assert_allclose(np.linalg.norm(drawer.direction()), 1.0)
    with pytest.raises(RobotError, match="no task part 'fridge'"):
        fresh_scene.part("fridge")
