"""The shape of the packages: every module imports, the import rules hold, errors share a root.

The import rules are read from the source (every ``import`` statement, including
those inside functions and under ``TYPE_CHECKING``), so a lazy or typing-only
import that breaks a rule or closes a circle is caught too; circles are looked
for between modules and between subpackages, and the subpackages of ``study`` and
``analysis`` sit in declared layers that no arrow may climb. A run-time check per
package adds what the packages pull in transitively.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
import subprocess
import sys
from collections.abc import Callable, Iterable
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ["robot", "assist", "study", "analysis"]
ROOTS = {
    "robot": "RobotError",
    "assist": "AssistError",
    "study": "StudyError",
    "analysis": "AnalysisError",
}
FORBIDDEN = {
    "robot": ["torch", "assist", "study"],
    "assist": ["pybullet", "robot", "study"],
    "analysis": ["torch", "pybullet", "robot", "assist", "study"],
    "study": [],
}


@cache
def modules() -> tuple[str, ...]:
    """Every module of every package, found on disk."""
    names: list[str] = []
    for package in PACKAGES:
        names.append(package)
        pkg = importlib.import_module(package)
        for info in pkgutil.walk_packages(pkg.__path__, prefix=f"{package}."):
            names.append(info.name)
    return tuple(sorted(names))


def _source(module: str) -> Path:
    path = ROOT.joinpath(*module.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def _imports(module: str) -> list[tuple[int, str]]:
    """(line, imported module) of every import statement of ``module``'s source.

    Every statement counts: at the top, inside functions and under
    ``if TYPE_CHECKING:`` (a lazy or typing-only import is still an arrow between
    modules). ``from a.b import c`` names ``a.b.c`` when that is a module, else
    ``a.b``; relative imports are resolved against ``module``.
    """
    source = _source(module)
    tree = ast.parse(source.read_text(encoding="utf-8"))
    here = module.split(".") if source.name == "__init__.py" else module.split(".")[:-1]
    known = set(modules())
    out: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - node.level + 1]
                name = ".".join([*base, *([node.module] if node.module else [])])
            else:
                name = node.module or ""
            for alias in node.names:
                full = f"{name}.{alias.name}"
                out.append((node.lineno, full if full in known else name))
    return out


def _python(code: str) -> str:
    """What ``code`` prints, run in a fresh interpreter (nothing imported yet)."""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_the_packages_have_modules_to_check() -> None:
    found = modules()
    assert {"study.run.runner", "analysis.schema", "robot.safety"} <= set(found)
    assert len(found) > 60


@pytest.mark.parametrize("module", modules())
def test_every_module_imports(module: str) -> None:
    importlib.import_module(module)


@pytest.mark.parametrize("module", modules())
def test_no_module_imports_a_forbidden_package_or_another_packages_private_module(
    module: str,
) -> None:
    package = module.split(".")[0]
    bad = []
    for line, name in _imports(module):
        top = name.split(".")[0]
        if top in FORBIDDEN[package]:
            bad.append(f"line {line}: {name} ({package} must not import {top})")
        parts = name.split(".")
        if top in PACKAGES and top != package and any(p.startswith("_") for p in parts[1:]):
            bad.append(f"line {line}: {name} (a private module of {top})")
    assert not bad, f"{module}:\n" + "\n".join(bad)


# The arrows that close an import circle or point up a layer today, each named: (importer,
# imported). The list may only shrink: a new circle or upward arrow fails, and so does a listed
# arrow that is gone or harmless (take it off).
KNOWN_OFFENDERS: set[tuple[str, str]] = set()

# The layers of the subpackages (a module right under a package is its own node), top first.
# An arrow may point down or sideways, never up. A new subpackage is placed here.
LAYERS = {
    "study": [
        ["study.cli"],
        ["study.commands"],
        ["study.bench"],
        ["study.calibrate", "study.experiments", "study.replay", "study.session", "study.studies"],
        ["study.run"],
        ["study.protocol"],
        ["study.people"],
        ["study.store", "study.trial.devices"],
        ["study.trial"],
        ["study", "study.errors", "study.ids"],
    ],
    "analysis": [
        ["analysis"],
        ["analysis.report"],
        ["analysis.export", "analysis.figures"],
        ["analysis.power"],
        ["analysis.hypotheses"],
        ["analysis.load", "analysis.plan", "analysis.stats"],
        ["analysis.metrics"],
        [
            "analysis.authors_effort",
            "analysis.errors",
            "analysis.layout",
            "analysis.lazy",
            "analysis.schema",
        ],
    ],
}


def _node(module: str) -> str:
    """The subpackage ``module`` belongs to: its folder, or itself right under a package."""
    if _source(module).name == "__init__.py" or module.count(".") < 2:
        return module
    return module.rsplit(".", 1)[0]


@cache
def _arrows() -> frozenset[tuple[str, str]]:
    """Every (importer, imported) pair among the packages' modules, lazy imports included."""
    known = set(modules())
    return frozenset((m, n) for m in known for _, n in _imports(m) if n in known and n != m)


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One circle through each strongly connected part of ``graph`` with more than one node."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    parts: list[set[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            part = set()
            while True:
                top = stack.pop()
                part.add(top)
                if top == node:
                    break
            if len(part) > 1:
                parts.append(part)

    for node in sorted(graph):
        if node not in index:
            visit(node)
    circles = []
    for part in parts:  # walk inside the part back to its first node
        start = min(part)
        path, seen = [start], {start}
        while True:
            nxt = min(n for n in graph[path[-1]] if n in part)
            if nxt in seen:
                circles.append([*path[path.index(nxt) :], nxt])
                break
            path.append(nxt)
            seen.add(nxt)
    return circles


def _graph(arrows: Iterable[tuple[str, str]], node: Callable[[str], str]) -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for a, b in arrows:
        if node(a) != node(b):
            graph.setdefault(node(a), set()).add(node(b))
    return graph


def test_the_import_arrows_include_lazy_and_typing_only_imports() -> None:
    arrows = _arrows()
    # analysis/__init__ names its modules under TYPE_CHECKING only; study.cli imports lazily.
    assert ("analysis", "analysis.report") in arrows
    assert ("study.experiments.return_new", "analysis.load") in arrows  # inside a function


def test_every_known_offender_is_still_there() -> None:
    gone = sorted(set(KNOWN_OFFENDERS) - _arrows())
    assert not gone, f"these arrows are gone: take them off KNOWN_OFFENDERS: {gone}"


def test_no_import_circles_among_the_modules() -> None:
    circles = _circles(_graph(_arrows() - set(KNOWN_OFFENDERS), lambda m: m))
    assert not circles, "import circles:\n" + "\n".join(" -> ".join(c) for c in circles)


def test_no_import_circles_among_the_subpackages() -> None:
    circles = _circles(_graph(_arrows() - set(KNOWN_OFFENDERS), _node))
    assert not circles, "circles between subpackages:\n" + "\n".join(
        " -> ".join(c) for c in circles
    )


def _reaches(start: str, goal: str, arrows: frozenset[tuple[str, str]]) -> bool:
    seen, todo = {start}, [start]
    while todo:
        here = todo.pop()
        for a, b in arrows:
            if a == here and b not in seen:
                if b == goal:
                    return True
                seen.add(b)
                todo.append(b)
    return False


def test_every_known_offender_closes_a_circle_or_points_up() -> None:
    arrows = _arrows()
    idle = sorted(
        (a, b)
        for a, b in KNOWN_OFFENDERS
        if not _reaches(b, a, arrows) and not _tier(_node(a)) > _tier(_node(b)) >= 0
    )
    assert not idle, f"listed in KNOWN_OFFENDERS but harmless (take them off): {idle}"


def _tier(node: str) -> int:
    """The layer of ``node``, 0 at the top; -1 for a package without declared layers."""
    layers = LAYERS.get(node.split(".")[0])
    if layers is None:
        return -1
    for i, layer in enumerate(layers):
        if node in layer:
            return i
    raise AssertionError(f"{node} is in no layer of LAYERS[{node.split('.')[0]!r}]: place it")


def test_every_subpackage_has_a_layer() -> None:
    for module in modules():
        _tier(_node(module))


def test_no_import_points_up_a_layer() -> None:
    up = sorted(
        f"{a} -> {b}"
        for a, b in _arrows() - set(KNOWN_OFFENDERS)
        if a.split(".")[0] == b.split(".")[0] and _tier(_node(a)) > _tier(_node(b)) >= 0
    )
    assert not up, "arrows up a layer:\n" + "\n".join(up)


@pytest.mark.parametrize("package", sorted(p for p in FORBIDDEN if FORBIDDEN[p]))
def test_a_package_pulls_in_none_of_its_forbidden_modules_at_run_time(package: str) -> None:
    names = [m for m in modules() if m.split(".")[0] == package]
    code = (
        "import importlib, sys\n"
        f"for m in {names!r}: importlib.import_module(m)\n"
        f"print(','.join(m for m in {FORBIDDEN[package]!r} if m in sys.modules))"
    )
    pulled = _python(code)
    assert pulled == "", f"{package} imported {pulled}"


@pytest.mark.parametrize("module", modules())
def test_every_exception_class_derives_from_its_packages_root(module: str) -> None:
    package = module.split(".")[0]
    root = getattr(importlib.import_module(f"{package}.errors"), ROOTS[package])
    mod = importlib.import_module(module)
    strays = [
        name
        for name, cls in inspect.getmembers(mod, inspect.isclass)
        if cls.__module__ == module and issubclass(cls, BaseException) and not issubclass(cls, root)
    ]
    assert not strays, f"{module}: {strays} do not derive from {package}.{ROOTS[package]}"


def _isort_key(name: str) -> tuple[int, str]:
    """isort's order (ruff's RUF022): CONSTANTS, then Classes, then functions, each sorted."""
    kind = 0 if name.isupper() else 1 if name[:1].isupper() else 2
    return kind, name


@pytest.mark.parametrize("module", [m for m in modules() if _source(m).name == "__init__.py"])
def test_a_package_init_says_what_is_inside_and_its_all_is_sorted_and_real(module: str) -> None:
    mod = importlib.import_module(module)
    assert (mod.__doc__ or "").strip(), f"{module} has no docstring"
    names = list(getattr(mod, "__all__", []))
    assert names == sorted(names, key=_isort_key), f"{module}.__all__ is not sorted"
    for name in names:
        assert getattr(mod, name, None) is not None, f"{module}.__all__ lists {name!r}"


def test_no_file_of_the_packages_is_over_400_lines() -> None:
    long = {
        str(path.relative_to(ROOT)): n
        for package in PACKAGES
        for path in (ROOT / package).rglob("*.py")
        if (n := len(path.read_text(encoding="utf-8").splitlines())) > 400
    }
    assert not long, f"files over 400 lines: {long}"


def test_the_command_line_starts_without_the_heavy_libraries() -> None:
    code = (
        "import sys\n"
        "from study.cli import build_parser\n"
        "build_parser()\n"
        "print(','.join(m for m in ('torch', 'pybullet', 'matplotlib', 'pandas', 'scipy') "
        "if m in sys.modules))"
    )
    assert _python(code) == ""


def test_a_lazy_face_loads_a_name_once_and_refuses_unknown_ones() -> None:
    code = (
        "import sys, robot\n"
        "assert 'robot.scene' not in sys.modules\n"
        "scene = robot.Scene\n"
        "assert 'robot.scene' in sys.modules and vars(robot)['Scene'] is scene\n"
        "try:\n"
        "    robot.Nothing\n"
        "except AttributeError as exc:\n"
        "    print(exc)\n"
    )
    assert _python(code) == "module 'robot' has no attribute 'Nothing'"


def test_the_lazy_faces_above_robot_share_one_helper() -> None:
    """robot, the bottom layer, imports no other package and keeps its own seven lines."""
    faces = [
        m
        for m in modules()
        if _source(m).name == "__init__.py" and "_LAZY" in vars(importlib.import_module(m))
    ]
    assert sorted(faces) == ["analysis", "robot", "study.run", "study.trial"]
    robot_face = _source("robot").read_text(encoding="utf-8")
    assert "import analysis" not in robot_face and "from analysis" not in robot_face
    for face in [f for f in faces if f != "robot"]:
        text = _source(face).read_text(encoding="utf-8")
        assert "__getattr__ = lazy_names(__name__, _LAZY)" in text, face
        assert "def __getattr__" not in text, face


def test_every_test_listed_slow_still_exists() -> None:
    """tests/slow_tests.txt names files and test functions; a renamed test must be renamed there."""
    gone = []
    for line in (ROOT / "tests" / "slow_tests.txt").read_text(encoding="utf-8").splitlines():
        entry = line.split("#", 1)[0].strip()
        if not entry:
            continue
        path, _, name = entry.partition("::")
        source = ROOT / path
        if not source.is_file() or (name and f"def {name}(" not in source.read_text("utf-8")):
            gone.append(entry)
    assert not gone, f"tests/slow_tests.txt lists tests that do not exist: {gone}"
