"""A folder written whole or not at all: build it beside its target, fsync, rename.

:class:`AtomicFolder` collects the files of a dataset in a hidden temp folder
next to the target (``.<name>.partial-<pid>-<token>``), fsyncs every file and
folder, and renames it into place on :meth:`AtomicFolder.commit`. An error (or
a kill) before that leaves no folder under the target's name: a reader never
sees half a dataset that looks whole. Leaving the ``with`` block without a
commit removes the temp folder. An existing target is refused unless
``overwrite``; then it is moved aside, the new folder renamed in, and the old
one deleted.
"""

from __future__ import annotations

import os
import secrets
import shutil
from pathlib import Path
from types import TracebackType

from analysis.errors import AnalysisError

PARTIAL_MARK = ".partial-"
"""Part of the name of a folder being built (it also starts with a dot)."""


class ExportError(AnalysisError):
    """An export cannot be written, or a written one does not hold the documented layout."""


def _fsync(path: Path, *, folder: bool) -> None:
    flags = os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if folder else 0)
    fd = os.open(path, flags)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class AtomicFolder:
    """The temp folder of a dataset being written, renamed to ``target`` on commit.

    Args:
        target: The folder to create.
        overwrite: Replace an existing ``target`` (else it is refused).

    Raises:
        ExportError: If ``target`` exists (without ``overwrite``) or its parent
            folder cannot hold the temp folder.
    """

    def __init__(self, target: str | Path, *, overwrite: bool = False) -> None:
        self.target = Path(target).absolute()
        self.overwrite = overwrite
        if self.target.exists() and not overwrite:
            raise ExportError(f"{self.target} exists: choose a new folder (or overwrite it)")
        token = f"{os.getpid()}-{secrets.token_hex(4)}"
        self.root = self.target.with_name(f".{self.target.name}{PARTIAL_MARK}{token}")
        try:
            self.target.parent.mkdir(parents=True, exist_ok=True)
            self.root.mkdir()
        except OSError as exc:
            raise ExportError(f"cannot create {self.root}: {exc}") from exc
        self.committed = False

    def write_bytes(self, relative: str, data: bytes) -> Path:
        """Write ``data`` to ``relative`` (``/``-separated) inside the folder, fsynced."""
        path = self.root.joinpath(*relative.split("/"))
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "xb") as handle:
                handle.write(data)
                handle.flush()
                os.fsync(handle.fileno())
        except OSError as exc:
            raise ExportError(f"cannot write {relative} of {self.target}: {exc}") from exc
        return path

    def commit(self) -> Path:
        """Sync every folder and rename the dataset into place.

        Returns:
            The target folder.
        """
        try:
            for folder, _, _ in sorted(os.walk(self.root), key=lambda w: -len(w[0])):
                _fsync(Path(folder), folder=True)
            old = None
            if self.target.exists():
                old = self.target.with_name(f".{self.target.name}.old-{secrets.token_hex(4)}")
                os.rename(self.target, old)
            os.rename(self.root, self.target)
            _fsync(self.target.parent, folder=True)
        except OSError as exc:
            raise ExportError(f"cannot move the export into {self.target}: {exc}") from exc
        self.committed = True
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return self.target

    def discard(self) -> None:
        """Remove the temp folder (nothing happens after a commit)."""
        if not self.committed:
            shutil.rmtree(self.root, ignore_errors=True)

    def __enter__(self) -> AtomicFolder:
        """Build the folder in a ``with`` block; leaving it uncommitted discards it."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Discard the temp folder unless it was committed."""
        self.discard()
