import importlib
import subprocess
import sys

import pytest

PACKAGES = ["robot", "assist", "study", "analysis"]


@pytest.mark.parametrize("package", ["robot", "assist", "analysis"])
def test_every_name_in_all_exists_and_all_is_sorted(package: str) -> None:
    module = importlib.import_module(package)
    names = list(module.__all__)
    assert names == sorted(names)
    for name in names:
        assert hasattr(module, name), f"{package}.__all__ lists {name!r}, which does not exist"


FORBIDDEN = {
    "robot": ["torch", "assist", "study"],
    "assist": ["pybullet", "robot", "study"],
    "analysis": ["torch", "pybullet", "robot", "assist", "study"],
}


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_a_package_imports_none_of_its_forbidden_modules(package: str) -> None:
    code = (
        f"import sys, {package}; "
        f"bad = [m for m in {FORBIDDEN[package]!r} if m in sys.modules]; "
        "print(','.join(bad))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"{package} imported {out.stdout.strip()}"


@pytest.mark.parametrize(
    ("package", "root"),
    [
        ("robot", "RobotError"),
        ("assist", "AssistError"),
        ("study.errors", "StudyError"),
        ("analysis", "AnalysisError"),
    ],
)
def test_each_package_has_one_exception_root(package: str, root: str) -> None:
    exc = getattr(importlib.import_module(package), root)
    assert issubclass(exc, Exception)
