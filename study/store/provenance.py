"""Which code made a run: the git commit of the source tree and whether it had local changes.

:func:`code_revision` looks at the folder the ``study`` package was imported
from. When that folder's parent is a git checkout (a ``.git`` folder, or the
``.git`` file of a worktree), it records the commit and whether tracked files
differ from it; an installed package (site-packages) has no checkout and
gets ``None``. It asks the ``git`` program first; without one it reads
``.git/HEAD`` and the ref it names (``dirty`` is then unknown, ``None``).
Nothing here raises: provenance never stops a run.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path
from typing import Any

import study

_SHA = re.compile(r"^[0-9a-f]{40}$")
_GIT_TIMEOUT_S = 10.0


def source_root() -> Path:
    """The folder that holds the ``study`` package (a checkout's top, or site-packages)."""
    return Path(study.__file__).resolve().parents[1]


def _git_dir(root: Path) -> Path | None:
    """The git folder of a checkout at ``root``: ``.git``, or where a worktree's ``.git`` points."""
    dot = root / ".git"
    if dot.is_dir():
        return dot
    if dot.is_file():
        text = dot.read_text(encoding="utf-8").strip()
        if text.startswith("gitdir:"):
            target = Path(text.removeprefix("gitdir:").strip())
            return target if target.is_absolute() else (root / target).resolve()
    return None


def _git(root: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(
            ["git", "-C", str(root), *args],
            capture_output=True,
            text=True,
            timeout=_GIT_TIMEOUT_S,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def _read_ref(git_dir: Path, ref: str) -> str | None:
    """The commit a ref names, from its loose file or ``packed-refs`` (of the common folder)."""
    folders = [git_dir]
    common = git_dir / "commondir"
    if common.is_file():
        folders.append((git_dir / common.read_text(encoding="utf-8").strip()).resolve())
    for folder in folders:
        loose = folder / ref
        if loose.is_file():
            sha = loose.read_text(encoding="utf-8").strip()
            return sha if _SHA.match(sha) else None
        packed = folder / "packed-refs"
        if packed.is_file():
            for line in packed.read_text(encoding="utf-8").splitlines():
                sha, _, name = line.partition(" ")
                if name.strip() == ref and _SHA.match(sha):
                    return sha
    return None


def _head_from_files(git_dir: Path) -> str | None:
    head = (git_dir / "HEAD").read_text(encoding="utf-8").strip()
    if head.startswith("ref:"):
        return _read_ref(git_dir, head.removeprefix("ref:").strip())
    return head if _SHA.match(head) else None


def code_revision(root: Path | None = None) -> dict[str, Any] | None:
    """The code revision of the source tree at ``root`` (default: :func:`source_root`).

    Args:
        root: Top folder of the source tree.

    Returns:
        ``{"commit": sha or None, "dirty": bool or None, "method": "git" or "files"}``
        for a git checkout (``dirty``: tracked files differ from the commit;
        untracked files do not count), ``None`` when ``root`` is no checkout or
        nothing could be read.
    """
    try:
        top = (root or source_root()).resolve()
        git_dir = _git_dir(top)
        if git_dir is None:
            return None
        head = _git(top, "rev-parse", "--verify", "HEAD")
        if head is not None and _SHA.match(head.strip()):
            status = _git(top, "status", "--porcelain", "--untracked-files=no")
            dirty = None if status is None else bool(status.strip())
            return {"commit": head.strip(), "dirty": dirty, "method": "git"}
        return {"commit": _head_from_files(git_dir), "dirty": None, "method": "files"}
    except (OSError, UnicodeDecodeError, ValueError):
        return None
