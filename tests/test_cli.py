import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from study.cli import main


def test_render_writes_a_picture_of_the_scene(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "scene.png"
    assert main(["render", "--out", str(out), "--width", "160", "--height", "120"]) == 0
    image = np.asarray(Image.open(out).convert("RGB"))
    assert image.shape == (120, 160, 3)
    assert image.std() > 10  # a picture, not a blank frame
    assert str(out) in capsys.readouterr().out


def test_demo_reports_what_the_filter_did(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["demo", "--out", str(tmp_path)]) == 0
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
