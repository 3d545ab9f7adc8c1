"""Shared fixtures: one physics client per test module, one smoke run per test session."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from support.smoke_run import smoke_run_folder

from robot.panda import Panda
from robot.scene import Scene


@pytest.fixture(scope="module")
def scene() -> Iterator[Scene]:
    with Scene() as s:
        yield s


@pytest.fixture()
def fresh_scene(scene: Scene) -> Scene:
    scene.reset()
    return scene


@pytest.fixture(scope="module")
def panda() -> Iterator[Panda]:
    with Panda() as p:
        yield p


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The session's smoke run (recorded once, shared by xdist workers); copy before writing."""
    return smoke_run_folder(tmp_path_factory)
