"""Real sessions: the experimenter starts, skips, redoes and stops trials from a text stream,
a stopped session resumes another day, the survey is asked and validated, and `sari session`
runs in the PyBullet window (on Xvfb) where Return aborts a trial."""

from __future__ import annotations

import hashlib
import io
import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from support.whole_runs import IN_CI
from support.xvfb import start_xvfb, stop_xvfb

from assist.base import NoAssist
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.cli import main
from study.errors import UsageError
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.protocol import Protocol, load_protocol, protocol_sha256
from study.run import PhaseOrderError, SessionHooks, TrialInfo, run_participant
from study.session import HASHED_INDICES, participant_index, run_session
from study.store import RecordingError, RunStore
from study.trial.devices import ReplayDevice
from study.trial.loop import run_trial
from study.trial.tasks import Task, get_task
from study.trial.teleop import DeviceParticipant, InterfaceConfig, Participant

REPO = Path(__file__).resolve().parents[1]
TRAIN = {"sari": {"steps": 20, "disc_steps": 5, "warm_steps": 5}}

PROTOCOL = """\
study: session-test
version: "1"
seed: 0
participants:
  real: {input: keyboard, ids: [P07, P08]}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 2
  - name: learn
    requires: [demos]
    tasks: [notepad]
    conditions: [sari]
    trials_per_task: 1
survey:
  scales: {recognize: 1, prefer: 2}
  low: 1
  high: 7
"""

ONE_TRIAL = """\
study: session-gui
version: "1"
participants:
  real: {input: keyboard}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
survey:
  scales: {prefer: 1}
"""

PUSH = np.tile([1.0, 0.0, 0.0], (10, 1))
"""A short push, then the record ends: the replayed stop key aborts the trial."""


def _write(tmp_path: Path, text: str, name: str = "protocol.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.fixture()
def protocol_file(tmp_path: Path) -> Path:
    return _write(tmp_path, PROTOCOL)


@pytest.fixture(scope="module")
def reach() -> np.ndarray:
    """u_H of a noise-free simulated participant reaching the notepad without help."""
    with Scene() as scene:
        result = run_trial(
            scene,
            get_task("notepad"),
            SimulatedParticipant(SimulatedConfig(sigma=0.0), InterfaceConfig()),
            NoAssist(),
            SafetyFilter(),
            rng=np.random.default_rng(0),
        )
    assert result.success
    return np.array(result.steps["u_h"])


class _Replaying(DeviceParticipant):
    """A person replayed from logs: trial i plays scripts[i] (the last one from then on)."""

    def __init__(self, scripts: Sequence[np.ndarray]) -> None:
        self.scripts = list(scripts)
        self.count = 0
        super().__init__(ReplayDevice(self.scripts[0]))

    def reset(self, task: Task, rng: np.random.Generator) -> None:
        self.device = ReplayDevice(self.scripts[min(self.count, len(self.scripts) - 1)])
        self.count += 1


def _session(
    protocol: Path | Protocol,
    folder: Path,
    answers: str,
    scripts: Sequence[np.ndarray],
    participant: str = "P07",
    **kwargs: Any,
) -> tuple[Any, str]:
    out = io.StringIO()
    result = run_session(
        protocol,
        participant,
        out=folder,
        train=TRAIN,
        stdin=io.StringIO(answers),
        stdout=out,
        gui=False,
        paced=False,
        make_participant=lambda scene: _Replaying(scripts),
        **kwargs,
    )
    return result, out.getvalue()


def test_a_scripted_session_redoes_skips_stops_and_resumes_where_it_stopped(
    protocol_file: Path, tmp_path: Path, reach: np.ndarray
) -> None:
    folder = tmp_path / "run"
    # day 1: start, redo (the redo is aborted by the stop key), keep, skip, stop
    day1 = "\nr\n\n\ns\nq\n"
    result, said = _session(protocol_file, folder, day1, [reach, PUSH])
    assert not result.complete and result.stopped_at == "learn-000" and result.trials == 3
    assert "trial 1 of 2" in said and "task notepad | condition noassist | attempt 1" in said
    assert "attempt 2 (redo)   [demos-000-r1]" in said
    assert "success after" in said and "aborted after" in said
    assert "to continue:" in said and "--participant P07" in said and "--resume" in said
    stopped = pd.read_parquet(folder / "trials.parquet")  # finalized after the stop
    assert list(stopped["trial_id"]) == ["demos-000", "demos-000-r1", "demos-001"]
    assert list(stopped["outcome"]) == ["success", "aborted", "skipped"]
    assert list(stopped["attempt"]) == [0, 1, 0]

    # day 2: an unknown answer is asked again; the survey re-asks a bad value and a non-number
    day2 = "x\n\n\n9\nfour\n4\n5\n6\n\n"
    result, said = _session(protocol_file, folder, day2, [reach], resume=True)
    assert result.complete and result.stopped_at is None and result.trials == 4
    prompts = [line for line in said.splitlines() if line.startswith("    task ")]
    assert len(prompts) == 1 and prompts[0].endswith("[learn-000]")  # no prompt for day 1
    assert "unknown answer 'x'" in said
    assert said.count("is not a whole number from 1 to 7") == 2
    assert "'9' is not" in said and "'four' is not" in said
    trials = pd.read_parquet(folder / "trials.parquet")
    assert list(trials["trial_id"]) == ["demos-000", "demos-000-r1", "demos-001", "learn-000"]
    assert list(trials["outcome"][:3]) == ["success", "aborted", "skipped"]
    assert trials["outcome"].iloc[3] in ("success", "aborted", "timeout")
    assert set(trials["participant"]) == {"P07"}
    survey = pd.read_parquet(folder / "survey.parquet")
    assert list(survey["item"]) == ["recognize_1", "prefer_1", "prefer_2"]
    assert list(survey["value"]) == [4.0, 5.0, 6.0]
    assert not survey["synthetic"].any() and set(survey["participant"]) == {"P07"}
    assert (folder / "steps" / "P07.parquet").is_file()


def test_a_second_participant_shares_the_run_folder_and_may_redo_the_survey_answers(
    protocol_file: Path, tmp_path: Path, reach: np.ndarray
) -> None:
    folder = tmp_path / "shared"
    result, _ = _session(protocol_file, folder, "q\n", [reach])
    assert result.trials == 0
    # P08 in the same folder: every trial, then the survey answered twice (r: ask again)
    answers = "\n\n\n\n\n\n" + "1\n2\n3\nr\n7\n7\n7\n\n"
    result, said = _session(protocol_file, folder, answers, [PUSH], participant="P08")
    assert result.complete and result.index == 1  # its position in participants.real.ids
    assert "answers: recognize_1=1, prefer_1=2, prefer_2=3" in said
    survey = pd.read_parquet(folder / "survey.parquet")
    assert list(survey["participant"]) == ["P08"] * 3 and list(survey["value"]) == [7.0] * 3
    trials = pd.read_parquet(folder / "trials.parquet")
    assert set(trials["participant"]) == {"P08"} and set(trials["outcome"]) == {"aborted"}


def test_the_last_trial_of_a_required_phase_cannot_be_skipped_when_none_ran(
    protocol_file: Path, tmp_path: Path, reach: np.ndarray
) -> None:
    result, said = _session(protocol_file, tmp_path / "run", "s\ns\nq\n", [reach])
    assert "cannot skip: no trial of phase 'demos' has run for P07" in said
    assert "'learn' requires one" in said
    assert result.stopped_at == "demos-001" and result.trials == 1


class _SkipAll(SessionHooks):
    def participant(self, scene: Scene) -> Participant:
        return _Replaying([PUSH])

    def before(self, info: TrialInfo) -> Any:
        return "skip"


def test_a_phase_whose_required_phase_was_all_skipped_is_reported_clearly(
    protocol_file: Path, tmp_path: Path
) -> None:
    protocol = load_protocol(protocol_file)
    folder = tmp_path / "run"
    meta = {
        "protocol": protocol.model_dump(mode="json"),
        "seed": protocol.seed,
        "participants": 1,
        "session": {"participant": "P07", "input": "keyboard"},
        "train": TRAIN,
    }
    store = RunStore.create(folder, meta, protocol_sha256(protocol))
    with pytest.raises(PhaseOrderError):
        run_participant(protocol, 0, store, 0, participant="P07", hooks=_SkipAll())
    with pytest.raises(PhaseOrderError, match="'learn' of P07 requires 'demos'.*cannot go on"):
        _session(protocol_file, folder, "", [PUSH], resume=True)
    assert (folder / "trials.parquet").is_file()


def test_end_of_input_stops_safely_before_anything_runs(
    protocol_file: Path, tmp_path: Path, reach: np.ndarray
) -> None:
    folder = tmp_path / "run"
    result, said = _session(protocol_file, folder, "", [reach])
    assert not result.complete and result.stopped_at == "demos-000" and result.trials == 0
    assert "end of input: stopping the session" in said
    assert "--resume" not in said  # nothing recorded: the same command starts it again
    assert len(pd.read_parquet(folder / "trials.parquet")) == 0
    with pytest.raises(UsageError, match="nothing to resume for P07"):
        _session(protocol_file, folder, "", [reach], resume=True)


def test_end_of_input_in_the_survey_records_no_answer(protocol_file: Path, tmp_path: Path) -> None:
    folder = tmp_path / "run"
    result, said = _session(protocol_file, folder, "\n\n\n\n\n\n4\n", [PUSH])
    assert not result.complete and result.stopped_at == "survey" and result.trials == 3
    assert "the survey is not recorded" in said
    assert len(pd.read_parquet(folder / "survey.parquet")) == 0
    result, _ = _session(protocol_file, folder, "1\n1\n1\n\n", [PUSH], resume=True)
    assert result.complete and len(pd.read_parquet(folder / "survey.parquet")) == 3


@pytest.mark.parametrize(
    ("text", "participant", "match"),
    [
        (PROTOCOL, "P99", r"'P99' is not in .*participants.real.ids \(listed: P07, P08\)"),
        (ONE_TRIAL, "Alice", r"'Alice' is not a pseudonym.*like P07 \(never a name\)"),
        ((REPO / "protocols" / "smoke.yaml").read_text(), "P07", r"simulated.*`sari run`"),
    ],
    ids=["unknown-id", "a-name", "simulated-protocol"],
)
def test_bad_sessions_are_refused_before_a_folder_is_made(
    tmp_path: Path, text: str, participant: str, match: str
) -> None:
    with pytest.raises(UsageError, match=match):
        _session(_write(tmp_path, text), tmp_path / "run", "", [PUSH], participant=participant)
    assert not (tmp_path / "run").exists()


def test_a_participant_with_recorded_data_needs_resume_and_a_changed_protocol_is_refused(
    protocol_file: Path, tmp_path: Path
) -> None:
    folder = tmp_path / "run"
    _session(protocol_file, folder, "\n\nq\n", [PUSH])
    with pytest.raises(UsageError, match="P07 already has recorded data.*--resume"):
        _session(protocol_file, folder, "", [PUSH])
    changed = _write(tmp_path, PROTOCOL.replace("seed: 0", "seed: 1"), "changed.yaml")
    with pytest.raises(RecordingError, match="protocol changed"):
        _session(changed, folder, "", [PUSH], resume=True)


def test_keyboard_input_without_the_window_is_refused(protocol_file: Path, tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="needs the GUI"):
        run_session(protocol_file, "P07", out=tmp_path / "run", gui=False, stdin=io.StringIO())


def test_the_participant_index_is_the_listed_position_else_a_stable_hash(
    protocol_file: Path, tmp_path: Path
) -> None:
    listed = load_protocol(protocol_file)
    assert [participant_index(listed, p) for p in ("P07", "P08")] == [0, 1]
    unlisted = load_protocol(_write(tmp_path, ONE_TRIAL, "open.yaml"))
    expected = int(hashlib.sha256(b"P42").hexdigest(), 16) % HASHED_INDICES
    assert participant_index(unlisted, "P42") == expected


def test_the_cli_reports_a_bad_session_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    smoke = str(REPO / "protocols" / "smoke.yaml")
    code = main(["session", smoke, "--participant", "P07", "--out", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("sari: error:") and "`sari run`" in err


# ----------------------------------------------------------------------------- GUI
@pytest.fixture(scope="module")
def xvfb() -> Iterator[str]:
    """A display of our own Xvfb (never a real desktop: keys are typed into it)."""
    binary, xdotool = shutil.which("Xvfb"), shutil.which("xdotool")
    if binary is None or xdotool is None:
        if IN_CI:
            pytest.fail("Xvfb and xdotool are required in CI (Debian xvfb, xdotool)")
        pytest.skip("the GUI session test needs Xvfb and xdotool")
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

    def wait_for(self, text: str, timeout: float, poke: Any = None) -> None:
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
                return
        raise AssertionError(f"no line with {text!r}; saw:\n{''.join(self.seen[-40:])}")


def test_sari_session_in_the_window_records_a_trial_aborted_with_return(
    xvfb: str, tmp_path: Path
) -> None:
    xdotool = shutil.which("xdotool")
    assert xdotool is not None
    env = {**os.environ, "DISPLAY": xvfb, "PYTHONUNBUFFERED": "1"}
    folder = tmp_path / "run"
    command = [sys.executable, "-m", "study.cli", "session", str(_write(tmp_path, ONE_TRIAL))]
    command += ["--participant", "P07", "--input", "keyboard", "--out", str(folder)]
    proc = subprocess.Popen(
        [*command, "--countdown", "0"],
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

    try:
        lines.wait_for("[Enter] start", timeout=60)  # software GL on a busy machine
        window = xdo("search", "--sync", "--name", "Bullet Physics").split()[0]
        xdo("windowfocus", "--sync", window)
        send("\n")
        lines.wait_for("running", timeout=5)
        # Return until the trial ends: a key hit before the trial's first step is discarded
        lines.wait_for("aborted after", timeout=10, poke=lambda: xdo("key", "Return"))
        lines.wait_for("[Enter] keep", timeout=5)
        send("\n")
        lines.wait_for("prefer_1", timeout=10)
        send("3\n")
        lines.wait_for("[Enter] record", timeout=5)
        send("\n")
        proc.stdin.close()
        assert proc.wait(timeout=15) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    trials = pd.read_parquet(folder / "trials.parquet")
    assert list(trials["outcome"]) == ["aborted"] and list(trials["participant"]) == ["P07"]
    survey = pd.read_parquet(folder / "survey.parquet")
    assert list(survey["value"]) == [3.0] and not survey["synthetic"].any()


def test_a_session_of_a_protocol_with_a_plan_records_the_plans_sha256(
    tmp_path: Path, reach: np.ndarray
) -> None:
    import json

    from analysis.plan import plan_sha256

    protocol = load_protocol(REPO / "protocols" / "paper_real.yaml")
    assert protocol.analysis is not None
    folder = tmp_path / "run"
    result, _ = _session(protocol, folder, "", [reach], participant="P01")
    assert result.trials == 0  # end of input: stopped before the first trial
    meta = json.loads((folder / "meta.json").read_text())
    assert meta["plan_sha256"] == plan_sha256(protocol.plan)
