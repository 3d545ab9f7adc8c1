from __future__ import annotations

import base64
import hashlib
import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import jsonschema
import numpy as np
import pandas as pd
import pytest
from PIL import Image
from support.smoke_run import copy_run, write_study_run, write_tiny_run

from analysis.hypotheses import effort_table
from analysis.load import MissingFileError, load
from analysis.report import REPORT_DIR, ReportError, load_schema, power_table, write_report

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
IMG = re.compile(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"')


@pytest.fixture(scope="module")
def smoke_report(smoke_run: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The report of a copy of the smoke run (the shared run stays untouched)."""
    run = copy_run(smoke_run, tmp_path_factory.mktemp("smoke") / "run")
    return write_report(run)


@pytest.fixture(scope="module")
def study_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The report of a synthetic paper-sized run, where every hypothesis can be tested."""
    return write_report(write_study_run(tmp_path_factory.mktemp("study") / "run", plan=True))


def _stats(index: Path) -> dict:
    def no_constant(name: str) -> None:
        raise AssertionError(f"stats.json holds {name}, which is not JSON")

    return json.loads((index.parent / "stats.json").read_text(), parse_constant=no_constant)


def _digests(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and REPORT_DIR not in p.relative_to(folder).parts
    }


# ---------------------------------------------------------------- stats.json


@pytest.mark.parametrize("which", ["smoke_report", "study_report"])
def test_stats_json_validates_against_the_schema(
    which: str, request: pytest.FixtureRequest
) -> None:
    index: Path = request.getfixturevalue(which)
    assert index == index.parent.parent / REPORT_DIR / "index.html"
    stats = _stats(index)
    jsonschema.Draft202012Validator.check_schema(load_schema())
    jsonschema.validate(stats, load_schema())
    assert [h["hypothesis"] for h in stats["hypotheses"]] == ["H1", "H2", "H3", "Likert"]
    assert stats["run"] == "run"


def test_the_schema_rejects_a_hypothesis_without_a_verdict(study_report: Path) -> None:
    stats = _stats(study_report)
    del stats["hypotheses"][0]["supported"]
    with pytest.raises(jsonschema.ValidationError, match="'supported' is a required property"):
        jsonschema.validate(stats, load_schema())


def test_stats_of_the_study_hold_every_test_the_effort_and_the_power(study_report: Path) -> None:
    run = load(study_report.parent.parent)
    stats = _stats(study_report)
    assert stats["seed"] == run.seed and stats["protocol_sha256"] == run.meta["protocol_sha256"]
    h1 = stats["hypotheses"][0]
    assert h1["supported"] is True and len(h1["tests"]) == 4  # two margins, both below No Assist
    assert h1["tests"][0]["report"].startswith("t(5) = ")
    n_tests = sum(len(h["tests"]) for h in stats["hypotheses"])
    assert len(stats["power"]) == n_tests
    expected = effort_table(run.trials)
    assert [(r["phase"], r["condition"]) for r in stats["effort"]] == list(
        zip(expected["phase"], expected["condition"], strict=True)
    )
    np.testing.assert_allclose([r["mean"] for r in stats["effort"]], expected["mean"])


def test_power_table_has_a_row_per_test(study_report: Path) -> None:
    table = power_table(study_report.parent.parent)
    assert isinstance(table, pd.DataFrame)
    for column in ("hypothesis", "comparison", "effect_size", "n_observed", "n_required"):
        assert column in table.columns
    assert len(table) == len(_stats(study_report)["power"])


# ---------------------------------------------------------------- the page


def test_the_page_shows_the_run_every_verdict_and_every_test(study_report: Path) -> None:
    page = study_report.read_text()
    stats = _stats(study_report)
    assert "<title>sari study report: synthetic-paper (run)</title>" in page
    assert "protocol sha256" in page and stats["protocol_sha256"] in page
    for h in stats["hypotheses"]:
        assert f"<h2>{h['hypothesis']}: {h['verdict']}</h2>" in page
        for test in h["tests"]:
            assert html.escape(test["report"]) in page
    assert "Effort per phase and condition" in page and "<h2>Power</h2>" in page
    assert "synthetic" in page  # the survey answers are flagged


def test_every_figure_is_an_embedded_png(study_report: Path) -> None:
    images = IMG.findall(study_report.read_text())
    # H1, H2, H3, Likert, then effort overview, beta and paths.
    assert len(images) == 7
    for data in images:
        assert base64.b64decode(data).startswith(b"\x89PNG\r\n\x1a\n")
    assert not list(study_report.parent.glob("*.png"))  # nothing beside the page


def test_the_smoke_report_says_what_could_not_be_tested(smoke_report: Path) -> None:
    page = smoke_report.read_text()
    assert page.count("not evaluable:") >= 3  # two participants are too few for any test
    assert "<h2>H1: not evaluable</h2>" in page
    assert len(IMG.findall(page)) >= 5


def test_writing_the_report_reads_the_run_and_writes_only_the_report(
    smoke_run_copy: Path,
) -> None:
    before = _digests(smoke_run_copy)
    first = write_report(smoke_run_copy)
    again = write_report(smoke_run_copy)  # replaces the report, leaves no temp file
    assert first == again
    assert _digests(smoke_run_copy) == before
    assert sorted(p.name for p in again.parent.iterdir()) == ["index.html", "stats.json"]


def test_the_report_can_go_elsewhere_but_not_into_the_recordings(
    smoke_run_copy: Path, tmp_path: Path
) -> None:
    index = write_report(smoke_run_copy, tmp_path / "elsewhere")
    assert index == tmp_path / "elsewhere" / "index.html"
    for bad in (smoke_run_copy, smoke_run_copy / "steps", smoke_run_copy / "models" / "x"):
        with pytest.raises(ReportError, match="refusing to write the report"):
            write_report(smoke_run_copy, bad)
    other = write_tiny_run(tmp_path / "other")
    with pytest.raises(ReportError, match="it is a run folder"):
        write_report(smoke_run_copy, other)


def test_a_report_of_a_missing_run_names_the_file(tmp_path: Path) -> None:
    with pytest.raises(MissingFileError, match="meta.json"):
        write_report(tmp_path)


@pytest.fixture()
def smoke_run_copy(smoke_run: Path, tmp_path: Path) -> Path:
    return copy_run(smoke_run, tmp_path / "run")


# ---------------------------------------------------------------- in a browser

_CHECK = """
<script>
window.addEventListener("load", () => {
  const images = Array.from(document.images);
  const ok = images.filter((im) => im.complete && im.naturalWidth > 0).length;
  const marker = document.createElement("p");
  marker.id = "figure-check";
  marker.textContent = `figures loaded: ${ok} of ${images.length}`;
  document.body.appendChild(marker);
});
</script>
"""


def _chromium() -> str:
    path = shutil.which("chromium") or (
        "/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None
    )
    if path is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is not installed (.ci/run installs Debian's chromium)")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    return path


def _browse(chromium: str, profile: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *args],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )


def test_the_report_opens_in_chromium_with_every_figure_loaded(
    study_report: Path, tmp_path: Path
) -> None:
    chromium = _chromium()
    page = study_report.read_text()
    n_images = len(IMG.findall(page))
    probe = tmp_path / "probe.html"
    probe.write_text(page.replace("</body>", _CHECK + "</body>"))
    dom = _browse(
        chromium, tmp_path / "profile", "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()
    ).stdout
    assert f"figures loaded: {n_images} of {n_images}" in dom

    shot = tmp_path / "report.png"
    _browse(
        chromium,
        tmp_path / "profile",
        f"--screenshot={shot}",
        "--window-size=1280,4000",
        "--hide-scrollbars",
        study_report.as_uri(),
    )
    pixels = np.asarray(Image.open(shot).convert("RGB"))
    assert pixels.shape[:2] == (4000, 1280)
    inked = (pixels < 200).any(axis=2).mean()
    colours = len(np.unique(pixels.reshape(-1, 3), axis=0))
    assert inked > 0.03, f"the screenshot is nearly blank ({inked:.1%} inked)"
    assert colours > 200  # figures, not just text
    if os.environ.get("SARI_KEEP_SCREENSHOT"):
        shutil.copy(shot, os.environ["SARI_KEEP_SCREENSHOT"])


def test_every_trial_of_the_report_links_to_the_command_that_replays_it(
    smoke_report: Path,
) -> None:
    from analysis.load import load

    page = smoke_report.read_text(encoding="utf-8")
    run = load(smoke_report.parent.parent)
    assert len(run.trials) > 0
    for row in run.trials.itertuples():
        command = f"--participant {row.participant} --trial {row.trial_id} --gif"
        assert command in page, command


# ---------------------------------------------------------------- the plan (issue 13)


def test_stats_json_has_the_registered_plans_sha256_and_a_verdict_each(study_report: Path) -> None:
    run = load(study_report.parent.parent)
    stats = _stats(study_report)
    assert stats["plan_sha256"] == run.meta["plan_sha256"]
    assert stats["plan"]["deviation"] is False and stats["plan"]["registered_sha256"]
    assert [h["verdict"] for h in stats["hypotheses"]] == [
        "supported",
        "supported",
        "supported",
        "not evidence",
    ]
    assert stats["plan_sha256"] in study_report.read_text()
    assert {r["hypothesis"] for r in stats["rule_power"]} == {"H1", "H2", "H3", "Likert"}


def test_the_schema_refuses_supported_true_with_another_verdict(study_report: Path) -> None:
    stats = _stats(study_report)
    stats["hypotheses"][3]["supported"] = True  # Likert: not evidence
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(stats, load_schema())


def test_another_plan_is_marked_as_a_deviation(tmp_path: Path) -> None:
    run = write_study_run(tmp_path / "run", plan=True)
    text = (Path(__file__).parents[1] / "protocols" / "paper.yaml").read_text()
    other = tmp_path / "other.yaml"
    other.write_text(text.replace("value: 1.2", "value: 1.5"))
    index = write_report(run, plan=other)
    stats = _stats(index)
    assert stats["plan"]["deviation"] is True
    assert stats["plan_sha256"] != stats["plan"]["registered_sha256"]
    assert "DEVIATION from the registered plan" in index.read_text()
    # six participants are fewer than the other plan's eight; the survey is synthetic
    verdicts = [h["verdict"] for h in stats["hypotheses"]]
    # (H1-H3, then the authors' effort as the secondary dv of each)
    assert verdicts == ["not evaluable"] * 6 + ["not evidence"]


def test_a_run_without_a_plan_is_analysed_with_the_default_plan_and_says_so(
    tmp_path: Path,
) -> None:
    from analysis.plan import default_plan, plan_sha256

    index = write_report(write_study_run(tmp_path / "run"))
    stats = _stats(index)
    assert stats["plan_sha256"] == plan_sha256(default_plan())
    assert stats["plan"]["registered_sha256"] is None
    assert "registers no analysis plan" in stats["plan"]["note"]
    assert "registers no analysis plan" in index.read_text()


def test_sari_report_prints_every_verdict(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from study.cli import main

    run = write_study_run(tmp_path / "run", plan=True)
    assert main(["report", str(run)]) == 0
    out = capsys.readouterr().out
    assert "     H1: supported" in out and " Likert: not evidence (synthetic" in out
    assert "plan sha256 " in out


def test_a_meta_json_plan_edited_and_its_hash_removed_is_a_deviation_at_the_top(
    tmp_path: Path,
) -> None:
    """Why: editing H1's margin and alpha and deleting plan_sha256 read "the registered plan"."""
    from analysis.report import write_report

    run = write_study_run(tmp_path / "run", plan=True)
    meta = json.loads((run / "meta.json").read_text())
    h1 = meta["protocol"]["analysis"]["hypotheses"]["H1"]
    h1["margin"]["value"], h1["alpha"] = 0.5, 0.05
    del meta["plan_sha256"]
    (run / "meta.json").write_text(json.dumps(meta))
    path = write_report(run)
    stats = json.loads((path.parent / "stats.json").read_text())
    assert stats["plan"]["deviation"] is True
    assert any("was changed after the run started" in d for d in stats["deviations"])
    assert any("not the plan registered when the run started" in d for d in stats["deviations"])
    page = path.read_text()
    banner = page.index("DEVIATION: this report does not analyse the run as registered")
    assert banner < page.index("<h2>Run</h2>") and banner < page.index("<h2>Hypotheses</h2>")
    # recomputing the hash in meta.json does not hide it: the journal keeps the original
    from analysis.plan import plan_from_mapping, plan_sha256

    meta["plan_sha256"] = plan_sha256(plan_from_mapping(meta["protocol"]["analysis"]))
    (run / "meta.json").write_text(json.dumps(meta))
    stats = json.loads((write_report(run).parent / "stats.json").read_text())
    assert stats["plan"]["deviation"] is True and stats["deviations"]


def test_an_untouched_run_has_no_deviation_and_stats_json_names_the_code(
    study_report: Path,
) -> None:
    stats = _stats(study_report)
    assert stats["deviations"] == [] and stats["plan"]["integrity"] == []
    provenance = stats["provenance"]
    assert len(provenance["analysis_source_sha256"]) == 64
    assert set(provenance["definitions"]) >= {"effort", "complete", "round", "failed_trials"}
    # the attempts table counts the planned trials against the kept ones
    attempts = {(a["phase"], a["condition"]): a for a in stats["attempts"]}
    assert all(a["redone"] == 0 and a["skipped"] == 0 for a in attempts.values())
    # success per condition with a Wilson interval around the rate
    for row in stats["success"]:
        assert row["low"] <= row["rate"] <= row["high"]
