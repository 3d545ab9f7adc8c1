"""The participant's window and the experimenter's terminal in a real GUI session.

Under a private Xvfb (skipped without Xvfb and xdotool): the trial's target is
marked in the window, a slow machine's warning stays off the participant's
screen, PyBullet's own output stays off the experimenter's terminal, and the
outcome line gives the trial's input time and mean beta as recorded.
"""

from __future__ import annotations

import os
import queue
import re
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from support.whole_runs import IN_CI
from support.xvfb import start_xvfb, stop_xvfb

from analysis.load import load
from robot._bullet import WINDOW
from study.trial.display import MARKER_COLOUR

REPO = Path(__file__).resolve().parents[1]

ONE_TRIAL = """\
study: session-window
version: "1"
participants:
  real: {input: keyboard}
phases:
  - name: demos
    tasks: [soup_can]
    conditions: [noassist]
    trials_per_task: 1
"""

PYBULLET_NOISE = re.compile(
    r"argv\[|GL_VENDOR|GL_RENDERER|startThreads|MotionThreadFunc|ven = |semaphore|"
    r"Thread TERMINATED|numActiveThreads|X11 functions|b3Printf"
)
"""Lines PyBullet's GUI writes from C when it opens and closes (seen before the fix)."""


@pytest.fixture(scope="module")
def xvfb() -> Iterator[str]:
    binary, xdotool = shutil.which("Xvfb"), shutil.which("xdotool")
    if binary is None or xdotool is None:
        if IN_CI:
            pytest.fail("Xvfb and xdotool are required in CI (Debian xvfb, xdotool)")
        pytest.skip("the window test needs Xvfb and xdotool")
    proc, display, pipe = start_xvfb(binary)
    try:
        yield display
    finally:
        stop_xvfb(proc, pipe)


class _Lines:
    """The lines a subprocess writes, read on a thread so that waiting can time out."""

    def __init__(self, stream: Any) -> None:
        self.queue: queue.Queue[str] = queue.Queue()
        self.seen: list[str] = []
        threading.Thread(target=self._pump, args=(stream,), daemon=True).start()

    def _pump(self, stream: Any) -> None:
        for line in stream:
            self.queue.put(line)

    def wait_for(self, text: str, timeout: float, poke: Any = None) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if poke is not None:
                poke()
            try:
                line = self.queue.get(timeout=0.3)
            except queue.Empty:
                continue
            self.seen.append(line)
            if text in line:
                return line
        raise AssertionError(f"no line with {text!r}; saw:\n{''.join(self.seen[-40:])}")

    def rest(self) -> None:
        while not self.queue.empty():
            self.seen.append(self.queue.get())


def _marker_pixels(image: np.ndarray) -> int:
    want = np.array(MARKER_COLOUR) * 255
    return int(np.all(np.abs(image.astype(float) - want) <= 40, axis=2).sum())


def _warning_red_pixels(image: np.ndarray) -> int:
    """Red text pixels in the band under the instruction, where the warning used to be."""
    h = image.shape[0]
    band = image[int(0.10 * h) : int(0.20 * h), : int(0.6 * image.shape[1])].astype(int)
    r, g, b = band[..., 0], band[..., 1], band[..., 2]
    return int(((r > 170) & (g < 60) & (b < 60)).sum())


def test_the_window_marks_the_target_and_the_terminal_stays_quiet(
    xvfb: str, tmp_path: Path
) -> None:
    from PIL import ImageGrab

    xdotool = shutil.which("xdotool")
    assert xdotool is not None
    env = {**os.environ, "DISPLAY": xvfb, "PYTHONUNBUFFERED": "1"}
    protocol = tmp_path / "protocol.yaml"
    protocol.write_text(ONE_TRIAL)
    folder = tmp_path / "run"
    command = [sys.executable, "-m", "study.cli", "session", str(protocol), "--countdown", "1"]
    proc = subprocess.Popen(
        [*command, "--participant", "P07", "--input", "keyboard", "--out", str(folder)],
        cwd=REPO,
        env=env,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    assert proc.stdin is not None and proc.stdout is not None
    lines = _Lines(proc.stdout)

    def send(text: str) -> None:
        assert proc.stdin is not None
        proc.stdin.write(text)
        proc.stdin.flush()

    def xdo(*args: str) -> str:
        return subprocess.run(
            [xdotool, *args], env=env, check=True, capture_output=True, text=True, timeout=10
        ).stdout

    shots: list[np.ndarray] = []
    try:
        lines.wait_for("[Enter] start", timeout=90)  # software GL on a busy machine
        window = xdo("search", "--sync", "--name", "Bullet Physics").split()[0]
        xdo("windowfocus", "--sync", window)
        send("\n")
        lines.wait_for("running", timeout=10)
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:  # until the trial's screen is drawn
            time.sleep(1.0)
            shot = np.asarray(ImageGrab.grab(xdisplay=xvfb).convert("RGB"))
            shots.append(shot[: WINDOW[1], : WINDOW[0]])
            if _marker_pixels(shots[-1]) > 50:
                break
        time.sleep(2.0)  # past the slow-motion check (1 s into the trial)
        shot = np.asarray(ImageGrab.grab(xdisplay=xvfb).convert("RGB"))
        shots.append(shot[: WINDOW[1], : WINDOW[0]])
        xdo("keydown", "Up")
        time.sleep(1.0)
        xdo("keyup", "Up")
        outcome = lines.wait_for("aborted after", timeout=20, poke=lambda: xdo("key", "Return"))
        lines.wait_for("[Enter] keep", timeout=10)
        send("\n")
        proc.stdin.close()
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    lines.rest()
    said = "".join(lines.seen)
    assert _marker_pixels(shots[-1]) > 50, "no target marker in the window"
    assert _warning_red_pixels(shots[-1]) < 20, "a timing warning in the participant's window"
    noisy = [line for line in lines.seen if PYBULLET_NOISE.search(line)]
    assert not noisy, noisy
    assert "PyBullet's own messages go to" in said
    # the outcome line gives the recorded input time and mean beta, not nan
    found = re.search(r"input (\S+) s, mean beta (\S+)\)", outcome)
    assert found is not None, outcome
    trial = load(folder).trials.iloc[0]
    assert found.group(1) == f"{trial['input_time_s']:.2f}"
    assert found.group(2) == f"{trial['mean_beta']:.2f}"
