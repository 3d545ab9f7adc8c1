"""Kill a child run with SIGKILL once it has made the progress a test waits for.

The child must be started with ``start_new_session=True`` so that its process
group holds its workers too, and the kill takes them all.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Callable

import pytest


def kill_when(
    proc: subprocess.Popen[bytes], ready: Callable[[], bool], timeout: float, poll: float = 0.005
) -> None:
    """Wait until ``ready()``, then SIGKILL ``proc``'s process group (also on failure).

    Fails the test if the child ends first, or if ``ready()`` stays false for
    ``timeout`` seconds.
    """
    deadline = time.monotonic() + timeout
    try:
        while not ready():
            if proc.poll() is not None:
                err = proc.stderr.read().decode() if proc.stderr else ""
                pytest.fail(f"the run ended before the kill: {err}")
            if time.monotonic() > deadline:
                pytest.fail(f"no progress within {timeout:g} s")
            time.sleep(poll)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
