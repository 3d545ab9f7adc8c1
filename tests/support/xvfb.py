"""A private Xvfb display for the GUI tests (test_devices.py, test_session.py)."""

from __future__ import annotations

import os
import select
import subprocess
import time

import pytest


def start_xvfb(binary: str) -> tuple[subprocess.Popen[bytes], str, int]:
    """Start Xvfb on a free display: it writes "N\\n" to the pipe once clients can connect.

    The read end stays open while the server runs: Xvfb treats a failed write to
    it as fatal, and the number and its newline may arrive in separate writes.
    """
    read_fd, write_fd = os.pipe()
    proc = subprocess.Popen(
        [binary, "-displayfd", str(write_fd), "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
        pass_fds=(write_fd,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write_fd)
    received = b""
    deadline = time.monotonic() + 20.0
    while not received.endswith(b"\n") and time.monotonic() < deadline:
        ready, _, _ = select.select([read_fd], [], [], max(0.0, deadline - time.monotonic()))
        chunk = os.read(read_fd, 64) if ready else b""
        if not chunk:
            break
        received += chunk
    if not received.endswith(b"\n") or proc.poll() is not None:
        proc.kill()
        proc.wait()
        os.close(read_fd)
        pytest.fail(f"Xvfb did not start (reported {received!r}, exit code {proc.returncode})")
    return proc, f":{received.decode().strip()}", read_fd


def stop_xvfb(proc: subprocess.Popen[bytes], pipe: int) -> None:
    """Stop the server started by :func:`start_xvfb` and close its pipe."""
    proc.terminate()
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    os.close(pipe)
