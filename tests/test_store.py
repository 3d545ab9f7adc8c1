import hashlib
import json
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import store_writer

from analysis.plan.identity import canonical_sha256
from study.errors import StudyError
from study.store import (
    RecordingError,
    RunStore,
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_parquet,
)

SHA = hashlib.sha256(b"protocol v1").hexdigest()
OTHER_SHA = hashlib.sha256(b"protocol v2").hexdigest()
META = {"protocol": {"study": "unit", "phases": ["calibration", "training"]}, "seed": 11}
WRITER = Path(store_writer.__file__)
ROOT = WRITER.parents[2]


def make_steps(seed: int, n: int = 20) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    return pd.DataFrame(
        {
            "t": np.arange(1, n + 1) * 0.02,
            "q_0": rng.normal(size=n),
            "beta": rng.uniform(size=n),
            "button": rng.uniform(size=n) < 0.5,
            "filter_status": rng.integers(0, 3, size=n).astype(np.int8),
        }
    )


def make_row(index: int, wall: float = 0.0) -> dict[str, object]:
    return {
        "trial": index,
        "task": "cup" if index % 2 else "drawer",
        "success": index % 3 != 0,
        "duration_s": 0.02 * (index + 1),
        "reference_time_s": float("nan"),
        "wall_start_s": wall,
    }


def snapshot(folder: Path) -> dict[str, tuple[bytes, int]]:
    return {
        p.relative_to(folder).as_posix(): (p.read_bytes(), p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def expected_steps(records: list[tuple[str, str, pd.DataFrame]]) -> pd.DataFrame:
    frames = []
    for participant, trial_id, steps in records:
        frame = steps.copy()
        frame.insert(0, "trial_id", pd.Series(trial_id, index=frame.index, dtype="str"))
        frame.insert(0, "participant", pd.Series(participant, index=frame.index, dtype="str"))
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    return tmp_path / "run"


@pytest.fixture()
def store(folder: Path) -> RunStore:
    return RunStore.create(folder, META, SHA)


def record_three(store: RunStore) -> list[tuple[str, str, pd.DataFrame]]:
    records = [("P02", "t000", make_steps(1)), ("P01", "t000", make_steps(2, 7))]
    records.append(("P02", "t001", make_steps(3, 0)))
    for i, (participant, trial_id, steps) in enumerate(records):
        store.record_trial(participant, trial_id, 100 + i, steps, make_row(i))
    return records


# ---------------------------------------------------------------- create and open


def test_recording_error_is_a_study_error() -> None:
    assert issubclass(RecordingError, StudyError)


def test_create_makes_the_layout_and_open_reads_the_same_meta(store: RunStore, folder: Path):
    names = {p.name for p in folder.iterdir()}
    assert names == {"meta.json", "journal.jsonl", "parts", "models", "steps"}
    opened = RunStore.open(folder, expected_sha=SHA)
    assert opened.meta == store.meta
    assert opened.folder == folder
    assert opened.done() == set() and opened.recovered == ()


def test_meta_holds_the_protocol_its_sha_the_versions_the_seed_and_the_format(store: RunStore):
    meta = json.loads((store.folder / "meta.json").read_text())
    assert meta == store.meta
    assert meta["protocol"] == META["protocol"] and meta["seed"] == 11
    assert meta["protocol_sha256"] == SHA
    assert meta["format_version"] == 1
    assert set(meta["versions"]) == {"python", "numpy", "torch", "pybullet", "sari"}
    assert meta["versions"]["python"] == ".".join(map(str, sys.version_info[:3]))
    assert meta["versions"]["numpy"] == np.__version__
    assert datetime.fromisoformat(meta["created"]).tzinfo is not None


def test_create_refuses_a_folder_that_holds_a_run_and_changes_nothing(store, folder):
    record_three(store)
    before = snapshot(folder)
    with pytest.raises(RecordingError, match=f"{folder} already holds a run"):
        RunStore.create(folder, META, SHA)
    assert snapshot(folder) == before


def test_create_accepts_an_existing_empty_folder(folder: Path) -> None:
    folder.mkdir()
    assert RunStore.create(folder, META, SHA).done() == set()


@pytest.mark.parametrize("key", ["protocol_sha256", "versions", "created", "format_version"])
def test_create_refuses_meta_that_sets_a_key_the_store_writes(folder: Path, key: str) -> None:
    with pytest.raises(RecordingError, match=key):
        RunStore.create(folder, {**META, key: 1}, SHA)
    assert not folder.exists()


def test_create_refuses_a_malformed_protocol_sha(folder: Path) -> None:
    with pytest.raises(RecordingError, match="64 lowercase hex"):
        RunStore.create(folder, META, "abc")


def test_open_refuses_a_changed_protocol_and_changes_nothing(store, folder):
    record_three(store)
    before = snapshot(folder)
    message = f"protocol changed: recorded sha {SHA} != {OTHER_SHA}"
    with pytest.raises(RecordingError, match=message):
        RunStore.open(folder, expected_sha=OTHER_SHA)
    assert snapshot(folder) == before


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (None, "missing .*meta.json"),
        (b'{"format_version": 1, "crea', "corrupt .*meta.json"),
        (b"[1, 2]", "corrupt .*meta.json"),
        (b"\xff\xfe", "corrupt .*meta.json"),
    ],
)
def test_a_missing_or_corrupt_meta_json_is_refused_naming_it(store, folder, content, match):
    if content is None:
        (folder / "meta.json").unlink()
    else:
        (folder / "meta.json").write_bytes(content)
    with pytest.raises(RecordingError, match=match):
        RunStore.open(folder)


def test_a_meta_json_of_another_format_version_is_refused(store, folder):
    meta = {**store.meta, "format_version": 2}
    (folder / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(RecordingError, match="format version 2 is not supported"):
        RunStore.open(folder)


def test_a_folder_without_a_run_is_refused(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match="does not hold a run"):
        RunStore.open(tmp_path)


def test_a_missing_journal_is_refused(store, folder):
    (folder / "journal.jsonl").unlink()
    with pytest.raises(RecordingError, match="missing .*journal.jsonl"):
        RunStore.open(folder)


# ---------------------------------------------------------------- recording and reading


def test_recorded_trials_come_back_equal_from_the_store_and_the_files(store, folder):
    records = record_three(store)
    assert store.done() == {("P01", "t000"), ("P02", "t000"), ("P02", "t001")}
    store.finalize()
    # participant first, then journal order
    order = [records[1], records[0], records[2]]
    seeds = [101, 100, 102]
    rows = [
        {"participant": p, "trial_id": t, "seed": s, **make_row(i)}
        for (p, t, _), s, i in zip(order, seeds, [1, 0, 2], strict=True)
    ]
    trials = pd.DataFrame(rows)
    for table in (store.trials(), pd.read_parquet(folder / "trials.parquet")):
        pd.testing.assert_frame_equal(table, trials)
    for reader in (store, RunStore.open(folder, SHA)):
        pd.testing.assert_frame_equal(reader.steps(), expected_steps(order))
        pd.testing.assert_frame_equal(reader.trials(), trials)
    for participant in ("P01", "P02"):
        expected = expected_steps([r for r in order if r[0] == participant])
        pd.testing.assert_frame_equal(store.steps(participant), expected)
        on_disk = pd.read_parquet(folder / "steps" / f"{participant}.parquet")
        pd.testing.assert_frame_equal(on_disk, expected)


def test_the_journal_has_one_line_per_finished_trial(store, folder):
    record_three(store)
    header, *lines = [
        json.loads(line) for line in (folder / "journal.jsonl").read_text().splitlines()
    ]
    assert header == {
        "kind": "run",
        "protocol_sha256": SHA,
        "protocol_json_sha256": canonical_sha256(store.meta.get("protocol")),
        "plan_sha256": None,
    }
    assert [(x["kind"], x["participant"], x["trial_id"]) for x in lines] == [
        ("trial", "P02", "t000"),
        ("trial", "P01", "t000"),
        ("trial", "P02", "t001"),
    ]
    first = lines[0]
    assert first["seed"] == 100 and first["rows"] == 20
    part = (folder / first["part"]).read_bytes()
    assert first["part"] == "parts/P02/t000.parquet"
    assert first["sha256"] == hashlib.sha256(part).hexdigest()


def test_the_trial_row_file_keeps_the_row_and_its_ids(store, folder):
    store.record_trial("P01", "calib-3", 7, make_steps(0), {"condition": "noassist", "n": 1})
    row = json.loads((folder / "parts/P01/calib-3.trial.json").read_text())
    assert list(row) == ["participant", "trial_id", "seed", "condition", "n"]
    assert row["seed"] == 7


def test_finalize_twice_writes_identical_bytes(store, folder):
    record_three(store)
    store.record_survey("P01", survey_answers([5]))
    store.model_path("P01", 0).write_bytes(b"w")
    store.commit_model("P01", 0)
    store.finalize()
    first = snapshot(folder)
    store.finalize()
    RunStore.open(folder, SHA).finalize()
    second = snapshot(folder)
    assert {k: v[0] for k, v in first.items()} == {k: v[0] for k, v in second.items()}
    assert {"trials.parquet", "survey.parquet", "steps/P01.parquet"} <= set(second)


def test_rows_and_steps_with_different_columns_read_back_as_from_the_files(store, folder):
    store.record_trial("P01", "a", 0, make_steps(0, 3), {"phase": "calib", "ok": True})
    more = make_steps(1, 2).drop(columns="button").assign(extra=7)
    store.record_trial("P01", "b", 1, more, {"round": 2, "phase": "train"})
    store.finalize()
    trials = store.trials()
    pd.testing.assert_frame_equal(trials, pd.read_parquet(folder / "trials.parquet"))
    assert list(trials.columns) == ["participant", "trial_id", "seed", "phase", "ok", "round"]
    assert trials["ok"].tolist() == [True, None]
    assert trials["round"].isna().tolist() == [True, False]
    steps = store.steps("P01")
    pd.testing.assert_frame_equal(steps, pd.read_parquet(folder / "steps/P01.parquet"))
    assert list(steps.columns)[-1] == "extra" and steps["extra"].isna().sum() == 3
    assert steps["button"].isna().sum() == 2 and len(steps) == 5


def test_identical_frames_give_identical_parquet_bytes(tmp_path: Path) -> None:
    atomic_write_parquet(tmp_path / "a.parquet", make_steps(4))
    atomic_write_parquet(tmp_path / "b.parquet", make_steps(4))
    atomic_write_parquet(tmp_path / "c.parquet", make_steps(5))
    a, b, c = ((tmp_path / f"{x}.parquet").read_bytes() for x in "abc")
    assert a == b and a != c


def test_a_frame_index_is_not_written(tmp_path: Path) -> None:
    frame = make_steps(4).set_axis(range(100, 120))
    atomic_write_parquet(tmp_path / "x.parquet", frame)
    pd.testing.assert_frame_equal(
        pd.read_parquet(tmp_path / "x.parquet"), frame.reset_index(drop=True)
    )


def test_wall_columns_change_nothing_else_in_the_consolidated_files(tmp_path: Path) -> None:
    folders = [tmp_path / "a", tmp_path / "b"]
    for k, run in enumerate(folders):
        s = RunStore.create(run, META, SHA)
        for i in range(3):
            row = {"wall_start_s": 1000.0 * k + i, **make_row(i), "wall_end_s": float(k)}
            s.record_trial("P01", f"t{i}", i, make_steps(i), row)
        s.finalize()
    a, b = (pd.read_parquet(run / "trials.parquet") for run in folders)
    assert list(a.columns) == list(b.columns)
    assert list(a.columns)[:4] == ["participant", "trial_id", "seed", "wall_start_s"]
    wall = [c for c in a.columns if c.startswith("wall_")]
    assert not a[wall].equals(b[wall])
    pd.testing.assert_frame_equal(a.drop(columns=wall), b.drop(columns=wall))
    for rel in ("steps/P01.parquet", "survey.parquet", "parts/P01/t2.parquet"):
        assert (folders[0] / rel).read_bytes() == (folders[1] / rel).read_bytes()


def test_an_empty_run_finalizes_to_empty_tables(store, folder):
    store.finalize()
    assert list(pd.read_parquet(folder / "trials.parquet").columns) == [
        "participant",
        "trial_id",
        "seed",
    ]
    assert pd.read_parquet(folder / "survey.parquet").empty
    assert store.steps().empty and list(store.steps().columns) == ["participant", "trial_id"]


def test_steps_of_a_participant_without_trials_lists_the_known_ones(store):
    record_three(store)
    with pytest.raises(RecordingError, match=r"'P03'.*known: P01, P02"):
        store.steps("P03")


def test_a_trial_is_recorded_once(store, folder):
    record_three(store)
    with pytest.raises(RecordingError, match="'t000' of 'P01' is already recorded"):
        store.record_trial("P01", "t000", 1, make_steps(9), make_row(0))
    reopened = RunStore.open(folder, SHA)
    with pytest.raises(RecordingError, match="already recorded"):
        reopened.record_trial("P02", "t001", 1, make_steps(9), make_row(0))
    assert len((folder / "journal.jsonl").read_text().splitlines()) == 1 + 3  # header + trials


@pytest.mark.parametrize(
    "participant",
    [
        "jane.doe@example.org",
        "Jane Doe",
        "../P01",
        "P01/extra",
        "P01\\x",
        "",
        "07",
        "_P07",
        "P" * 33,
        "Pé",
        "P07\n",
        "p",
        "Anon_3",
        "x-y",
        "A" * 32,
        7,
        None,
    ],
)
def test_a_participant_must_be_a_pseudonym(store: RunStore, participant: object) -> None:
    with pytest.raises(RecordingError, match="not a pseudonym"):
        store.record_trial(participant, "t0", 0, make_steps(0), {})  # type: ignore[arg-type]
    with pytest.raises(RecordingError, match="not a pseudonym"):
        store.model_path(participant, 0)  # type: ignore[arg-type]
    with pytest.raises(RecordingError, match="not a pseudonym"):
        store.record_survey(participant, pd.DataFrame())  # type: ignore[arg-type]
    assert store.done() == set()
    assert list((store.folder / "parts").iterdir()) == []


@pytest.mark.parametrize("participant", ["P07", "S01", "ABC1234", "X00"])
def test_pseudonyms_of_the_one_rule_are_accepted(store, participant):
    store.record_trial(participant, "t0", 0, make_steps(0), {})
    assert store.done() == {(participant, "t0")}


@pytest.mark.parametrize("trial_id", ["", "../t0", "t/0", "_survey", ".hidden", "t 0", "x" * 65])
def test_a_trial_id_must_be_a_plain_file_name(store: RunStore, trial_id: str) -> None:
    with pytest.raises(RecordingError, match="trial id"):
        store.record_trial("P01", trial_id, 0, make_steps(0), {})


@pytest.mark.parametrize("seed", [1.5, True, "3", 2**63])
def test_a_seed_must_be_an_int64(store: RunStore, seed: object) -> None:
    with pytest.raises(RecordingError, match="seed"):
        store.record_trial("P01", "t0", seed, make_steps(0), {})  # type: ignore[arg-type]


def test_numpy_values_are_accepted_as_plain_values(store):
    row = {"n": np.int64(3), "ok": np.bool_(True), "x": np.float32(0.5)}
    store.record_trial("P01", "t0", np.int64(4), make_steps(0), row)  # type: ignore[arg-type]
    assert store.trials().iloc[0].to_dict() == {
        "participant": "P01",
        "trial_id": "t0",
        "seed": 4,
        "n": 3,
        "ok": True,
        "x": 0.5,
    }


@pytest.mark.parametrize(
    ("row", "match"),
    [
        ({"q_start": [0.0, 1.0]}, "'q_start' is a list"),
        ({"when": pd.Timestamp(0)}, "'when' is a Timestamp"),
        ({1: 2.0}, "keys must be strings"),
        ({"participant": "P02"}, "'participant' is 'P02', not 'P01'"),
        ({"seed": 8}, "'seed' is 8, not 0"),
    ],
)
def test_a_bad_trial_row_is_refused_before_anything_is_written(store, row, match):
    with pytest.raises(RecordingError, match=match):
        store.record_trial("P01", "t0", 0, make_steps(0), row)
    assert list((store.folder / "parts").rglob("*")) == []


def test_row_ids_that_agree_are_accepted_once(store):
    store.record_trial("P01", "t0", 3, make_steps(0), {"participant": "P01", "seed": 3, "x": 1})
    assert list(store.trials().columns) == ["participant", "trial_id", "seed", "x"]


def test_a_row_value_must_keep_its_column_type_across_trials(store, folder):
    store.record_trial("P01", "t0", 0, make_steps(0), {"score": 1.5, "note": None})
    store.record_trial("P01", "t1", 0, make_steps(0), {"score": 2, "note": "ok"})
    with pytest.raises(RecordingError, match="'score' is a str .* recorded number"):
        store.record_trial("P01", "t2", 0, make_steps(0), {"score": "high"})
    reopened = RunStore.open(folder)
    with pytest.raises(RecordingError, match="'note' is a bool .* recorded str"):
        reopened.record_trial("P01", "t2", 0, make_steps(0), {"note": True})
    reopened.finalize()
    assert pd.read_parquet(folder / "trials.parquet")["score"].tolist() == [1.5, 2.0]


@pytest.mark.parametrize(
    "steps",
    [
        pd.DataFrame({"participant": ["P02"], "t": [0.0]}),
        pd.DataFrame([[1.0, 2.0]], columns=["t", "t"]),
        pd.DataFrame({0: [1.0]}),
        "not a frame",
    ],
)
def test_bad_steps_are_refused(store: RunStore, steps: object) -> None:
    with pytest.raises(RecordingError, match="steps of trial 't0'"):
        store.record_trial("P01", "t0", 0, steps, {})  # type: ignore[arg-type]


# ---------------------------------------------------------------- models and surveys


def test_a_committed_checkpoint_and_its_sidecar_are_journaled_and_verified(store, folder):
    path = store.model_path("P01", 2)
    assert path.parent == folder / "models" / "P01"
    path.write_bytes(b"weights")
    path.with_suffix(".json").write_text('{"loss": 0.1}')
    store.commit_model("P01", 2)
    assert store.models() == {("P01", 2): folder / "models/P01/2.pt"}
    assert (folder / "models/P01/2.pt").read_bytes() == b"weights"
    assert (folder / "models/P01/2.json").read_text() == '{"loss": 0.1}'
    assert sorted(p.name for p in (folder / "models/P01").iterdir()) == ["2.json", "2.pt"]
    line = json.loads((folder / "journal.jsonl").read_text().splitlines()[-1])
    assert line["kind"] == "model" and line["round"] == 2
    assert line["sha256"] == hashlib.sha256(b"weights").hexdigest()
    assert RunStore.open(folder).models() == store.models()
    (folder / "models/P01/2.json").write_text('{"loss": 0.2}')
    with pytest.raises(RecordingError, match="corrupt .*models/P01/2.json"):
        RunStore.open(folder)


def test_a_checkpoint_without_sidecar_is_committed_alone(store, folder):
    store.model_path("P01", 0).write_bytes(b"w")
    store.commit_model("P01", 0)
    last = (folder / "journal.jsonl").read_text().splitlines()[-1]
    assert json.loads(last)["sidecar_sha256"] is None
    assert RunStore.open(folder).models() == {("P01", 0): folder / "models/P01/0.pt"}


def test_committing_a_checkpoint_that_was_not_saved_is_refused(store):
    path = store.model_path("P01", 1)
    with pytest.raises(RecordingError, match=f"no checkpoint at {path}"):
        store.commit_model("P01", 1)
    assert store.models() == {}


def test_a_round_is_committed_once(store):
    store.model_path("P01", 1).write_bytes(b"w")
    store.commit_model("P01", 1)
    with pytest.raises(RecordingError, match="round 1 of 'P01' is already committed"):
        store.model_path("P01", 1)
    with pytest.raises(RecordingError, match="already committed"):
        store.commit_model("P01", 1)


@pytest.mark.parametrize("round", [-1, 1.0, True])
def test_a_round_must_be_a_non_negative_int(store: RunStore, round: object) -> None:
    with pytest.raises(RecordingError, match="round"):
        store.model_path("P01", round)  # type: ignore[arg-type]


def test_model_path_clears_an_uncommitted_attempt(store, folder):
    path = store.model_path("P01", 3)
    path.write_bytes(b"old")
    path.with_suffix(".json").write_text("{}")
    reopened = RunStore.open(folder)  # the writer was killed before commit_model
    assert any("3.partial.pt: not journaled" in note for note in reopened.recovered)
    again = reopened.model_path("P01", 3)
    assert again == path and not path.exists() and not path.with_suffix(".json").exists()
    again.write_bytes(b"new")
    reopened.commit_model("P01", 3)
    assert (folder / "models/P01/3.pt").read_bytes() == b"new"
    assert not (folder / "models/P01/3.json").exists()


def survey_answers(values: list[int]) -> pd.DataFrame:
    n = len(values)
    return pd.DataFrame(
        {"scale": ["trust"] * n, "item": [f"i{k}" for k in range(n)], "value": values}
        | {"synthetic": [True] * n}
    )


def test_surveys_are_recorded_once_and_consolidated_by_participant(store, folder):
    store.record_survey("P02", survey_answers([1, 7]))
    store.record_survey("P01", survey_answers([4]))
    with pytest.raises(RecordingError, match="survey of 'P01' is already recorded"):
        store.record_survey("P01", survey_answers([5]))
    assert RunStore.open(folder).surveyed() == {"P01", "P02"}
    store.finalize()
    table = pd.read_parquet(folder / "survey.parquet")
    assert table["participant"].tolist() == ["P01", "P02", "P02"]
    assert table["value"].tolist() == [4, 1, 7]
    assert list(table.columns) == ["participant", "scale", "item", "value", "synthetic"]
    pd.testing.assert_frame_equal(store.survey(), table)


def test_survey_answers_must_have_the_survey_columns(store):
    with pytest.raises(RecordingError, match=r"lack columns \['synthetic'\]"):
        store.record_survey("P01", survey_answers([3]).drop(columns="synthetic"))


# ---------------------------------------------------------------- crashes, in process


class SimulatedCrash(Exception):
    """The process dies here."""


def crash(*_: object, **__: object) -> None:
    raise SimulatedCrash


def test_a_part_written_without_its_journal_line_is_ignored_and_overwritten(store, folder):
    store.record_trial("P01", "t0", 0, make_steps(0), make_row(0))
    store._journal = crash  # type: ignore[method-assign]
    with pytest.raises(SimulatedCrash):
        store.record_trial("P01", "t1", 1, make_steps(1), make_row(1))
    assert (folder / "parts/P01/t1.parquet").exists()  # written, but not journaled

    reopened = RunStore.open(folder, SHA)
    assert reopened.done() == {("P01", "t0")}
    assert any("parts/P01/t1.parquet: not journaled" in note for note in reopened.recovered)
    assert len(reopened.trials()) == 1 and len(reopened.steps()) == 20
    redo = make_steps(2, 5)
    reopened.record_trial("P01", "t1", 1, redo, make_row(1))
    again = RunStore.open(folder, SHA)
    assert again.recovered == ()
    pd.testing.assert_frame_equal(
        again.steps().iloc[20:].reset_index(drop=True), expected_steps([("P01", "t1", redo)])
    )


@pytest.mark.parametrize("cut", [2, 40, 200])
def test_a_cut_off_last_journal_line_is_dropped_reported_and_repaired_at_the_next_write(
    store, folder, cut
):
    record_three(store)
    journal = folder / "journal.jsonl"
    data = journal.read_bytes()
    kept = data[: data.rstrip(b"\n").rfind(b"\n") + 1]  # the first two lines
    journal.write_bytes(data[:-cut])  # the kill hit while the third line was being appended
    before = snapshot(folder)

    reopened = RunStore.open(folder, SHA)
    assert reopened.done() == {("P01", "t000"), ("P02", "t000")}
    assert any("cut-off last line" in note for note in reopened.recovered)
    assert snapshot(folder) == before  # opening alone writes nothing

    reopened.model_path("P01", 0).write_bytes(b"w")  # a line shorter than the cut-off one
    reopened.commit_model("P01", 0)
    model_line = journal.read_bytes()[len(kept) :]
    assert journal.read_bytes() == kept + model_line and model_line.count(b"\n") == 1
    reopened.record_trial("P02", "t001", 102, make_steps(3, 0), make_row(2))
    clean = RunStore.open(folder, SHA)
    assert clean.recovered == () and len(clean.done()) == 3 and len(clean.models()) == 1
    assert journal.read_bytes().startswith(kept + model_line)


def bad_sha_on_first_line(lines: list[bytes]) -> None:
    lines[0] = re.sub(rb'"sha256":"\w+"', b'"sha256":"x"', lines[0])


@pytest.mark.parametrize(
    ("damage", "match"),
    [
        (lambda lines: lines.__setitem__(1, b"}{ not json"), "line 3: Expecting value"),
        (lambda lines: lines.__setitem__(0, b'{"kind": "trial"}'), "line 2: bad or missing"),
        (lambda lines: lines.__setitem__(0, b'{"kind": "beer"}'), "line 2: expected an object"),
        (lambda lines: lines.__setitem__(1, lines[0]), "line 3: trial 't000' of 'P02' was alr"),
        (lambda lines: lines.insert(1, b""), "line 3"),
        (bad_sha_on_first_line, "line 2: sha256 must be a sha256"),
        (
            lambda lines: lines.__setitem__(0, lines[0].replace(b"parts/P02", b"parts/../P02")),
            "line 2: file is not 'parts/P02/t000.parquet'",
        ),
    ],
)
def test_a_corrupt_journal_line_before_the_last_is_an_error(store, folder, damage, match):
    record_three(store)
    journal = folder / "journal.jsonl"
    header, *lines = journal.read_bytes().split(b"\n")  # damage the records after the hashes
    damage(lines)
    journal.write_bytes(b"\n".join([header, *lines]))
    before = snapshot(folder)
    with pytest.raises(RecordingError, match=f"corrupt .*journal.jsonl {match}"):
        RunStore.open(folder)
    assert snapshot(folder) == before


def truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def flip(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("damage", [truncate, flip, Path.unlink])
@pytest.mark.parametrize(
    "rel",
    [
        "parts/P02/t000.parquet",
        "parts/P02/t000.trial.json",
        "parts/P02/t001.parquet",
        "parts/P01/_survey.parquet",
        "models/P01/0.pt",
    ],
)
def test_a_damaged_journaled_file_is_refused_naming_it(store, folder, damage, rel):
    record_three(store)
    store.record_survey("P01", survey_answers([2, 3]))
    store.model_path("P01", 0).write_bytes(bytes(range(256)))
    store.commit_model("P01", 0)
    damage(folder / rel)
    before = snapshot(folder)
    kind = "missing" if damage is Path.unlink else "corrupt"
    with pytest.raises(RecordingError, match=f"{kind} {folder / rel}"):
        RunStore.open(folder, SHA)
    assert snapshot(folder) == before


def test_stray_temp_files_are_reported_and_deleted_at_the_next_write(store, folder):
    stray = folder / "parts" / ".t0.parquet.4242-0.tmp"
    stray.write_bytes(b"half a file")
    reopened = RunStore.open(folder)
    assert any(".t0.parquet.4242-0.tmp: temp file" in note for note in reopened.recovered)
    assert stray.exists()
    reopened.record_trial("P01", "t0", 0, make_steps(0), {})
    assert not stray.exists()


def test_a_second_writer_on_the_same_run_is_detected(store, folder):
    other = RunStore.open(folder)
    store.record_trial("P01", "t0", 0, make_steps(0), {})
    with pytest.raises(RecordingError, match="is another process writing this run"):
        other.record_trial("P01", "t1", 0, make_steps(0), {})


# ---------------------------------------------------------------- atomic writes


@pytest.mark.parametrize("failing", ["replace", "fsync"])
@pytest.mark.parametrize(
    "write",
    [
        lambda path: atomic_write_bytes(path, b"new"),
        lambda path: atomic_write_json(path, {"new": 1}),
        lambda path: atomic_write_parquet(path, make_steps(1)),
    ],
)
def test_a_failed_atomic_write_keeps_the_old_file_and_leaves_no_temp_file(
    tmp_path, monkeypatch, failing, write
):
    target = tmp_path / "file"
    target.write_bytes(b"old")

    def broken(*_: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, failing, broken)
    with pytest.raises(RecordingError, match=f"cannot write {target}: .*No space left"):
        write(target)
    monkeypatch.undo()
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["file"]


def test_an_atomic_write_replaces_the_file_and_leaves_no_temp_file(tmp_path: Path) -> None:
    target = tmp_path / "file.json"
    atomic_write_json(target, {"a": np.float64(1.5), "b": np.arange(2), "c": float("nan")})
    atomic_write_json(target, {"a": np.int32(1), "b": [1, 2]})
    assert json.loads(target.read_text()) == {"a": 1, "b": [1, 2]}
    assert [p.name for p in tmp_path.iterdir()] == ["file.json"]


def test_an_atomic_write_of_something_not_json_able_writes_nothing(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match="cannot store .* as JSON"):
        atomic_write_json(tmp_path / "x.json", {"a": object()})
    assert list(tmp_path.iterdir()) == []


def test_an_atomic_write_into_a_missing_folder_is_a_recording_error(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match="cannot write"):
        atomic_write_bytes(tmp_path / "nope" / "x", b"")


# ---------------------------------------------------------------- property


_ROW = st.fixed_dictionaries(
    {
        "n": st.integers(-(2**63), 2**63 - 1),
        "x": st.floats(allow_nan=True, allow_infinity=True),
        "s": st.text(st.characters(blacklist_categories=("Cs",)), max_size=6),
        "b": st.one_of(st.none(), st.booleans()),
    }
)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["P01", "P02", "P03"]), _ROW), max_size=6))
def test_any_recorded_rows_read_back_in_participant_then_journal_order(trials) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        s = RunStore.create(Path(tmp) / "run", META, SHA)
        rows = []
        for k, (participant, row) in enumerate(trials):
            trial_id = f"t{9 - k}"  # journal order is not the order of the ids
            s.record_trial(participant, trial_id, k, make_steps(k, 2), row)
            rows.append({"participant": participant, "trial_id": trial_id, "seed": k, **row})
        s.finalize()
        rows.sort(key=lambda r: r["participant"])  # stable: journal order within one
        got = pd.read_parquet(Path(tmp) / "run" / "trials.parquet")
        if rows:
            expected = pd.DataFrame(rows)
            pd.testing.assert_frame_equal(got, expected)
            pd.testing.assert_frame_equal(RunStore.open(Path(tmp) / "run").trials(), expected)
        else:
            assert got.empty


# ---------------------------------------------------------------- kill -9


def test_a_run_killed_with_sigkill_resumes_to_the_tables_of_an_uninterrupted_run(tmp_path):
    atomic_write_parquet(tmp_path / "warm.parquet", make_steps(0))  # import pyarrow before timing
    pd.read_parquet(tmp_path / "warm.parquet")
    reference = tmp_path / "reference"
    start = time.perf_counter()
    store_writer.run(reference)
    duration = time.perf_counter() - start
    plan = {(p, store_writer.trial_id(i)) for k, p, i in store_writer.plan() if k == "trial"}

    killed = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, str(WRITER), str(killed)]
    moments = random.Random(20240611)
    progress = []
    for _ in range(5):
        proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
        assert proc.stdout is not None and proc.stderr is not None
        try:
            assert proc.stdout.readline() == b"ready\n", proc.stderr.read().decode()
            time.sleep(moments.uniform(0.02, 0.16) * duration)
        finally:
            proc.send_signal(signal.SIGKILL)
            proc.wait(timeout=10)
            proc.stdout.close()
            proc.stderr.close()
        assert proc.returncode == -signal.SIGKILL  # it was still recording
        store = RunStore.open(killed, expected_sha=store_writer.SHA)
        progress.append(len(store.done()))
    assert progress == sorted(progress)  # a kill never loses a journaled trial
    subprocess.run(command, check=True, capture_output=True, env=env, timeout=60)

    resumed = RunStore.open(killed, expected_sha=store_writer.SHA)
    original = RunStore.open(reference, expected_sha=store_writer.SHA)
    assert resumed.done() == original.done() == plan
    assert resumed.models().keys() == original.models().keys()
    assert resumed.surveyed() == original.surveyed() == set(store_writer.PARTICIPANTS)
    lines = [json.loads(x) for x in (killed / "journal.jsonl").read_text().splitlines()][1:]
    keys = [(x["kind"], x["participant"], x.get("trial_id", x.get("round"))) for x in lines]
    reference_lines = (reference / "journal.jsonl").read_text().splitlines()[1:]
    assert len(keys) == len(set(keys)) == len(reference_lines)  # complete, no duplicates

    tables = [pd.read_parquet(run / "trials.parquet") for run in (killed, reference)]
    wall = [c for c in tables[0].columns if c.startswith("wall_")]
    assert wall and list(tables[0].columns) == list(tables[1].columns)
    pd.testing.assert_frame_equal(tables[0].drop(columns=wall), tables[1].drop(columns=wall))
    for p in store_writer.PARTICIPANTS:
        pd.testing.assert_frame_equal(resumed.steps(p), original.steps(p))
        rel = f"steps/{p}.parquet"
        assert (killed / rel).read_bytes() == (reference / rel).read_bytes()
    for rel in ["survey.parquet", *(f"models/{p}/{r}.pt" for p, r in original.models())]:
        assert (killed / rel).read_bytes() == (reference / rel).read_bytes()
    assert not [p for p in killed.rglob("*") if p.name.endswith(".tmp")]


def test_only_text_columns_are_dictionary_encoded_and_values_round_trip(tmp_path: Path) -> None:
    frame = make_steps(40, 40).assign(label=["left", "right"] * 20, flag=[True, False] * 20)
    atomic_write_parquet(tmp_path / "x.parquet", frame)
    meta = pq.ParquetFile(tmp_path / "x.parquet").metadata
    group = meta.row_group(0)
    encoded = {
        group.column(i).path_in_schema: group.column(i).encodings for i in range(meta.num_columns)
    }
    assert "RLE_DICTIONARY" in encoded["label"]
    for name in ("t", "beta", "flag"):
        assert "RLE_DICTIONARY" not in encoded[name] and "PLAIN_DICTIONARY" not in encoded[name]
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "x.parquet"), frame)
