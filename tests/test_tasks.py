import dataclasses

import numpy as np
import pytest

from robot.command import SafeCommand
from robot.parts import Glass
from robot.scene import Scene
from study.errors import StudyError
from study.trial.tasks import KINDS, TASKS, DrawerRun, GlassRun, TaskRun, get_task


def test_unknown_task_lists_the_known_ones() -> None:
    with pytest.raises(
        StudyError, match="unknown task 'cupp' .*known: notepad, tape, soup_can, cup, drawer, glass"
    ):
        get_task("cupp")


def _drive(scene: Scene, target: np.ndarray, run, steps: int = 300) -> None:  # type: ignore[no-untyped-def]
    panda = scene.panda
    for _ in range(steps):
        err = target - panda.point("ee")
        if np.linalg.norm(err) < 0.004:
            return
        v = 2.0 * err
        v *= min(1.0, 0.15 / max(np.linalg.norm(v), 1e-9))
        joint = panda.cartesian_to_joint(v, posture_gain=1.0, orientation=panda.home_orientation)
        panda.apply(SafeCommand.unfiltered(panda, joint))
        run.step()


@pytest.mark.parametrize("name", ["notepad", "tape", "soup_can", "cup"])
def test_a_goal_succeeds_inside_its_tolerance_and_not_outside(
    fresh_scene: Scene, name: str
) -> None:
    task = get_task(name)
    run = task.begin(fresh_scene)
    assert run.progress() == pytest.approx(0.0, abs=1e-9)
    outside = run.target() + np.array([0.0, 0.0, task.tolerance + 0.01])
    _drive(fresh_scene, outside, run)
    assert not run.succeeded()
    assert 0.5 < run.progress() < 1.0
    _drive(fresh_scene, run.target(), run)
    assert run.succeeded()
    assert run.final_error() <= task.tolerance
    assert run.progress() > 0.95


def test_drawer_grasps_automatically_at_the_handle_and_succeeds_when_pulled(
    fresh_scene: Scene,
) -> None:
    task = get_task("drawer")
    run = task.begin(fresh_scene)
    handle = run.reach_target()
    _drive(
        fresh_scene,
        handle + 0.08 * fresh_scene.part("drawer").direction() + np.array([0, 0, 0.04]),
        run,
    )
    assert not run.grasped
    _drive(fresh_scene, handle, run)
    assert run.grasped and fresh_scene.panda.attached
    assert run.progress() == pytest.approx(0.5, abs=0.02)
    # once grasped, the target is beyond the required opening along the drawer axis
    pull = run.target() - run.final_target()
    np.testing.assert_allclose(
        pull / np.linalg.norm(pull), fresh_scene.part("drawer").direction(), atol=1e-9
    )
    _drive(fresh_scene, run.final_target() + 0.5 * pull, run)
    assert fresh_scene.part("drawer").achieved() >= task.amount
    assert run.succeeded() and run.progress() == pytest.approx(1.0)


def test_glass_succeeds_only_once_lifted_by_the_required_amount(fresh_scene: Scene) -> None:
    task = get_task("glass")
    run = task.begin(fresh_scene)
    _drive(fresh_scene, run.reach_target(), run)
    assert run.grasped and not run.succeeded()
    start = fresh_scene.panda.point("ee")
    _drive(fresh_scene, start + np.array([0, 0, task.amount * 0.6]), run)
    assert not run.succeeded()
    assert 0.5 < run.progress() < 1.0
    # the hand pressed the glass onto the table while closing in, so lift with some room
    _drive(fresh_scene, start + np.array([0, 0, task.amount + 0.02]), run)
    assert fresh_scene.part("glass").achieved() >= task.amount
    assert run.succeeded()


def test_every_task_has_a_positive_timeout_and_tolerance() -> None:
    for task in TASKS.values():
        assert task.timeout > 0 and task.tolerance > 0
        assert (task.kind == "skill") == (task.amount > 0)


def test_each_task_runs_as_the_kind_of_its_scene_part(scene: Scene) -> None:
    kinds = {name: type(task.begin(scene)) for name, task in TASKS.items()}
    assert kinds == {
        **{g: TaskRun for g in ("notepad", "tape", "soup_can", "cup")},
        "drawer": DrawerRun,
        "glass": GlassRun,
    }
    assert set(KINDS) == {"reach", "drawer", "glass"}


def test_a_task_whose_kind_disagrees_with_its_part_is_refused(scene: Scene) -> None:
    skill_on_a_goal = dataclasses.replace(get_task("drawer"), name="cup")
    with pytest.raises(StudyError, match="task cup is a skill, but its part is a reach part"):
        skill_on_a_goal.begin(scene)
    goal_on_the_glass = dataclasses.replace(get_task("cup"), name="glass")
    with pytest.raises(StudyError, match="task glass is a goal, but its part is a glass part"):
        goal_on_the_glass.begin(scene)


@pytest.mark.parametrize("name", ["drawer", "glass", "cup"])
def test_the_reach_target_is_the_parts_point_at_every_state_stepped(
    fresh_scene: Scene, name: str
) -> None:
    # read once per physics state: after each step it is the part's point read afresh, and
    # a caller may change its copy without changing what the run reads next
    run = get_task(name).begin(fresh_scene)
    part, panda = fresh_scene.part(name), fresh_scene.panda
    mine = run.reach_target()
    mine += 1.0
    assert np.array_equal(run.reach_target(), part.reach_point())
    goal = part.reach_point() + np.array([0.0, 0.0, 0.05])
    for k in range(40):
        if isinstance(part, Glass) and k % 10 == 5:  # the part moves between two states
            part.place(part.reach_point() + np.array([0.002, 0.0, 0.0]))
        v = np.clip(2.0 * (goal - panda.point("ee")), -0.15, 0.15)
        joint = panda.cartesian_to_joint(v, posture_gain=1.0, orientation=panda.home_orientation)
        panda.apply(SafeCommand.unfiltered(panda, joint))
        run.step()
        assert np.array_equal(run.reach_target(), part.reach_point())
        distance = float(np.linalg.norm(part.reach_point() - panda.point("ee")))
        assert run.succeeded() == (not run.skill and distance <= run.task.tolerance)
