import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from study.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_render_writes_a_picture_of_the_scene(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "scene.png"
    assert main(["render", "--out", str(out), "--width", "160", "--height", "120"]) == 0
    image = np.asarray(Image.open(out).convert("RGB"))
    assert image.shape == (120, 160, 3)
    assert image.std() > 10  # a picture, not a blank frame
    assert str(out) in capsys.readouterr().out


def test_reach_reports_what_the_filter_did(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["reach", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "demo.json").read_text())
    assert (tmp_path / "demo.png").is_file()
    assert summary["faults"] == 0
    assert summary["clamped"] > 0 and "workspace[ee]" in summary["binding"]
    # the push into the table was stopped at the margin
    assert summary["min_ee_height_m"] >= summary["table_margin_m"] - 0.003
    assert summary["reached_s"]["into the table"] is None
    assert summary["reached_s"]["drawer handle"] is not None
    assert summary["drawer_opening_m"] > 0.1
    assert "picture:" in capsys.readouterr().out


def test_harness_errors_are_one_line_and_exit_status_2(tmp_path: Path) -> None:
    run = subprocess.run(
        [sys.executable, "-m", "study.cli", "bench", "sim", "-n", "0"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sari: error:") and "-n" in lines[0]
    assert "Traceback" not in run.stderr


def test_trial_prints_the_metrics_as_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        main(
            [
                "trial",
                "--task",
                "soup_can",
                "--style",
                "arc",
                "--sigma",
                "0.1",
                "--seed",
                "3",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    for key in (
        "success",
        "duration_s",
        "input_time_s",
        "effort",
        "final_error_m",
        "mean_beta",
        "faults",
    ):
        assert key in out
    assert out["success"] is True and out["faults"] == 0
    # unassisted: the reference is the trial itself, so effort is its input share
    assert out["effort"] == pytest.approx(out["input_time_s"] / out["duration_s"], abs=1e-3)
    assert 0.3 < out["effort"] <= 1.0
    assert out["final_error_m"] <= 0.02


def test_trial_writes_an_animated_gif(tmp_path: Path) -> None:
    gif = tmp_path / "trial.gif"
    assert main(["trial", "--task", "soup_can", "--gif", str(gif), "--fps", "4"]) == 0
    image = Image.open(gif)
    assert image.n_frames > 5
    first = np.asarray(image.convert("RGB"), dtype=int)
    image.seek(image.n_frames - 1)
    last = np.asarray(image.convert("RGB"), dtype=int)
    assert np.abs(first - last).mean() > 0.5  # the arm moved between the first and last frame


def test_trial_with_an_unknown_task_is_a_one_line_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["trial", "--task", "fridge"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown task 'fridge'" in err[0] and "known: notepad" in err[0]


def test_validate_summarizes_a_protocol(capsys: pytest.CaptureFixture[str]) -> None:
    smoke = str(ROOT / "protocols" / "smoke.yaml")
    assert main(["validate", smoke]) == 0
    out = capsys.readouterr().out
    assert f"{smoke}: valid" in out and "sha256:" in out and "revisit" in out


def test_validate_refuses_a_malformed_protocol_in_one_line(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert (
        main(["validate", str(ROOT / "tests" / "support" / "protocols_bad" / "bad_scene_key.yaml")])
        == 2
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad_scene_key.yaml: scene: unknown scene keys ['cupp']" in err[0]
