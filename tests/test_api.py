"""The shape of the packages: every module imports, the import rules hold, errors share a root.

The import rules are read from the source (every ``import`` statement, including
those inside functions), so a lazy import that breaks a rule is caught too; a
run-time check per package adds what the packages pull in transitively.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
import subprocess
import sys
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


def _imports(module: str, top_level_only: bool = False) -> list[tuple[int, str]]:
    """(line, imported module) of every import statement of ``module``'s source.

    ``from a.b import c`` names ``a.b.c`` when that is a module, else ``a.b``.
    With ``top_level_only``, imports inside functions and ``if TYPE_CHECKING:``
    blocks are left out (they do not run at import time).
    """
    tree = ast.parse(_source(module).read_text(encoding="utf-8"))
    nodes: list[ast.AST] = []

    def collect(node: ast.AST) -> None:
        if top_level_only and isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            return
        if (
            top_level_only
            and isinstance(node, ast.If)
            and "TYPE_CHECKING" in ast.unparse(node.test)
        ):
            for child in node.orelse:
                collect(child)
            return
        nodes.append(node)
        for child in ast.iter_child_nodes(node):
            collect(child)

    collect(tree)
    known = set(modules())
    out: list[tuple[int, str]] = []
    for node in nodes:
        if isinstance(node, ast.Import):
            out.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                full = f"{node.module}.{alias.name}"
                out.append((node.lineno, full if full in known else node.module))
    return out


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


def test_no_import_circles_among_the_modules() -> None:
    known = set(modules())
    graph = {
        m: sorted({n for _, n in _imports(m, top_level_only=True) if n in known and n != m})
        for m in known
    }
    state: dict[str, int] = {}  # 1: on the stack, 2: done
    stack: list[str] = []
    circles: list[list[str]] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in graph[node]:
            if state.get(nxt) == 1:
                circles.append([*stack[stack.index(nxt) :], nxt])
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)
    assert not circles, "import circles:\n" + "\n".join(" -> ".join(c) for c in circles)


@pytest.mark.parametrize("package", sorted(p for p in FORBIDDEN if FORBIDDEN[p]))
def test_a_package_pulls_in_none_of_its_forbidden_modules_at_run_time(package: str) -> None:
    names = [m for m in modules() if m.split(".")[0] == package]
    code = (
        "import importlib, sys\n"
        f"for m in {names!r}: importlib.import_module(m)\n"
        f"print(','.join(m for m in {FORBIDDEN[package]!r} if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"{package} imported {out.stdout.strip()}"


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
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
