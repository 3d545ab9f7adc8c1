"""Keep PyBullet's own output off the experimenter's terminal during a session.

PyBullet's GUI writes some forty lines from C (the OpenGL context, its
threads, "ven = Mesa/X.org"...) when the window opens and when it closes, and
its window thread writes more while the session runs, in between the
experimenter's prompts. Python cannot catch a C write, and the window thread
writes whenever it likes, so for the whole session file descriptors 1 and 2
point at a log file, while Python's ``sys.stdout`` and ``sys.stderr`` write to
copies of the terminal's descriptors: every prompt, outcome and warning of
sari still reaches the terminal, PyBullet's lines go to the log (whose path
the session prints once, for when something goes wrong in the window).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path


def _flush_c_stdio() -> None:
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None).fflush(None)


@contextlib.contextmanager
def native_output_to_log(enabled: bool = True) -> Iterator[Path | None]:
    """Send everything written to descriptors 1 and 2 to a log; Python's streams stay put.

    Args:
        enabled: Do it (False: change nothing and yield None).

    Yields:
        The log file's path (None when not enabled, or when the streams have no
        descriptors to move, e.g. under a test's captured output).
    """
    if not enabled:
        yield None
        return
    try:
        fds = (sys.stdout.fileno(), sys.stderr.fileno())
    except (AttributeError, OSError, ValueError):
        yield None  # not real descriptors (captured, redirected to objects): nothing to move
        return
    if fds != (1, 2):
        yield None
        return
    sys.stdout.flush()
    sys.stderr.flush()
    _flush_c_stdio()
    handle, name = tempfile.mkstemp(prefix="sari-pybullet-", suffix=".log")
    terminal_out, terminal_err = os.dup(1), os.dup(2)
    old_out, old_err = sys.stdout, sys.stderr
    new_out = open(terminal_out, "w", buffering=1, encoding=old_out.encoding, closefd=True)  # noqa: SIM115
    new_err = open(terminal_err, "w", buffering=1, encoding=old_err.encoding, closefd=True)  # noqa: SIM115
    try:
        os.dup2(handle, 1)
        os.dup2(handle, 2)
        sys.stdout, sys.stderr = new_out, new_err
        yield Path(name)
    finally:
        _flush_c_stdio()
        new_out.flush()
        new_err.flush()
        sys.stdout, sys.stderr = old_out, old_err
        os.dup2(new_out.fileno(), 1)
        os.dup2(new_err.fileno(), 2)
        new_out.close()
        new_err.close()
        os.close(handle)
