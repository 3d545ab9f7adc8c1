"""Shared fixtures: one physics client per test module keeps the suite fast."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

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
