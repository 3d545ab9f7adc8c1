"""Shared fixtures: one physics client per test module, one smoke run per test session."""

from __future__ import annotations

from support import numerics

numerics.pin()  # before anything imports NumPy: the goldens' code paths (support.numerics)

from collections.abc import Iterator  # noqa: E402
from pathlib import Path  # noqa: E402

import pytest  # noqa: E402
from support.smoke_run import smoke_run_folder  # noqa: E402

from robot.panda import Panda  # noqa: E402
from robot.scene import Scene  # noqa: E402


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


SLOW_LIST = Path(__file__).with_name("slow_tests.txt")
"""The tests measured slow (one node id, or a file, per line; ``#`` starts a comment)."""


def _slow_ids() -> frozenset[str]:
    if not SLOW_LIST.is_file():
        return frozenset()
    lines = (line.split("#", 1)[0].strip() for line in SLOW_LIST.read_text().splitlines())
    return frozenset(line for line in lines if line)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark ``slow`` every test that needs the session's smoke run, and every listed one.

    ``pytest -m "not slow"`` is the quick loop; ``make test`` runs everything.
    """
    listed = _slow_ids()
    for item in items:
        path = item.nodeid.split("::", 1)[0]
        base = item.nodeid.split("[", 1)[0]
        if "smoke_run" in getattr(item, "fixturenames", ()) or {item.nodeid, base, path} & listed:
            item.add_marker(pytest.mark.slow)
