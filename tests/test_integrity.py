"""The one integrity check every reading command shares, and the hashes journaled at run start.

Damage the store's resume already caught (a truncated part, a garbled journal line, a
bit-flipped model) must stop ``report``, ``export``, ``power`` and ``calibrate`` too, with
a message that says what to do next; a ``meta.json`` edited after the run started is a
deviation every command names, and a resume refuses it.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from analysis.plan import plan_from_mapping, plan_sha256
from analysis.plan.identity import canonical_sha256, hash_deviations, read_header
from study.store.integrity import IntegrityError, check_resumable, check_run


@pytest.fixture
def run(smoke_run: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(smoke_run, tmp_path / "run"))


def journal_lines(folder: Path) -> list[dict]:
    return [json.loads(x) for x in (folder / "journal.jsonl").read_text().splitlines()]


def test_a_run_journals_its_registered_hashes_on_its_first_line(run: Path) -> None:
    meta = json.loads((run / "meta.json").read_text())
    header = journal_lines(run)[0]
    assert header == read_header(run / "journal.jsonl")
    assert header["kind"] == "run"
    assert header["protocol_sha256"] == meta["protocol_sha256"]
    assert header["protocol_json_sha256"] == canonical_sha256(meta["protocol"])
    assert header["plan_sha256"] == meta["plan_sha256"]
    assert header["plan_sha256"] == plan_sha256(plan_from_mapping(meta["protocol"]["analysis"]))
    assert hash_deviations(meta, header) == []
    assert check_run(run).deviations == ()
    assert all(line["kind"] != "run" for line in journal_lines(run)[1:])


def _first(run: Path, kind: str) -> tuple[int, dict]:
    for number, line in enumerate(journal_lines(run), start=1):
        if line["kind"] == kind:
            return number, line
    raise AssertionError(f"no {kind} line")


def truncate_part(run: Path) -> int:
    number, line = _first(run, "trial")
    path = run / line["part"]
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    return number


def flip_model(run: Path) -> int:
    number, line = _first(run, "model")
    path = run / line["path"]
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))
    return number


def garble_line(run: Path) -> int:
    journal = run / "journal.jsonl"
    lines = journal.read_bytes().split(b"\n")
    lines[2] = lines[2][: len(lines[2]) // 2] + b"#" + lines[2][len(lines[2]) // 2 :]
    journal.write_bytes(b"\n".join(lines))
    return 3


COMMANDS: dict[str, Callable[[Path, Path], list[str]]] = {
    "report": lambda run, out: ["report", str(run)],
    "power": lambda run, out: ["power", str(run)],
    "export": lambda run, out: ["export", str(run), "--out", str(out / "dataset")],
    "calibrate": lambda run, out: ["calibrate", str(run), "--out", str(out / "calibration")],
}


@pytest.mark.parametrize("damage", [truncate_part, flip_model, garble_line])
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_reading_command_stops_at_damage_and_names_the_next_step(
    run: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    damage: Callable[[Path], int],
    command: str,
) -> None:
    from study.cli import main

    line = damage(run)
    before = sorted(p.relative_to(run) for p in run.rglob("*"))
    assert main(COMMANDS[command](run, tmp_path)) != 0
    err = capsys.readouterr().err
    assert "corrupt" in err
    assert f"next: restore the file from a backup, or delete line {line} of" in err
    assert f"sari resume {run}" in err
    # nothing was written: not into the run, not a dataset or calibration half made
    assert sorted(p.relative_to(run) for p in run.rglob("*")) == before
    assert not (tmp_path / "dataset").exists() and not (tmp_path / "calibration").exists()


def test_resume_names_the_same_next_step(run: Path) -> None:
    line = truncate_part(run)
    with pytest.raises(IntegrityError, match=f"delete line {line} of .*journal.jsonl"):
        check_resumable(run)


def test_a_protocol_edited_in_meta_json_is_a_deviation_and_resume_refuses_it(run: Path) -> None:
    meta = json.loads((run / "meta.json").read_text())
    meta["protocol"]["analysis"]["hypotheses"]["H1"]["alpha"] = 0.05
    del meta["plan_sha256"]
    (run / "meta.json").write_text(json.dumps(meta))
    deviations = check_run(run).deviations
    assert any("was changed after the run started" in d for d in deviations)
    assert any("plan_sha256" in d for d in deviations)
    with pytest.raises(IntegrityError, match="not what the run registered"):
        check_resumable(run)


def test_a_removed_first_line_cannot_be_verified(run: Path) -> None:
    journal = run / "journal.jsonl"
    journal.write_bytes(b"".join(journal.read_bytes().splitlines(keepends=True)[1:]))
    (deviation,) = check_run(run).deviations
    assert "cannot be verified" in deviation
