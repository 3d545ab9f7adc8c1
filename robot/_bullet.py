"""PyBullet, imported without its start-up banner.

PyBullet's C extension writes ``pybullet build time: ...`` to the standard
error stream when it is imported. A harness error must be one line on stderr,
and Python-level redirection cannot catch a C write, so the import runs with
file descriptors 1 and 2 pointed at /dev/null (C stdio flushed before they are
restored). Import failures still raise as usual.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def quiet_fds(*fds: int) -> Iterator[None]:
    """Silence everything written to the given file descriptors, from Python or from C."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved: list[tuple[int, int]] = []
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            with contextlib.suppress(OSError):  # a closed descriptor has nothing to protect
                saved.append((fd, os.dup(fd)))
                os.dup2(devnull, fd)
        yield
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None).fflush(None)
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


with quiet_fds(1, 2):
    import pybullet as pb


WINDOW = (1280, 720)
"""Size of the GUI window [px] (width, height): a set size, not PyBullet's default."""


def connect(gui: bool = False) -> int:
    """Start a PyBullet physics client: the GUI (a :data:`WINDOW` sized window), or DIRECT."""
    if gui:
        width, height = WINDOW
        return int(pb.connect(pb.GUI, options=f"--width={width} --height={height}"))
    return int(pb.connect(pb.DIRECT))


__all__ = ["WINDOW", "connect", "pb", "quiet_fds"]
