"""The code revision in meta.json: the checkout's commit and whether it had local changes."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from study.store import provenance
from study.store.errors import RecordingError
from study.store.meta import check_meta, new_meta
from study.store.provenance import code_revision


def _git(root: Path, *args: str) -> str:
    out = subprocess.run(
        ["git", "-C", str(root), *args], capture_output=True, text=True, check=True
    )
    return out.stdout.strip()


@pytest.fixture()
def repo(tmp_path: Path) -> Path:
    root = tmp_path / "src"
    root.mkdir()
    _git(root, "init", "-q", "-b", "main")
    (root / "a.py").write_text("x = 1\n")
    _git(root, "add", "a.py")
    _git(root, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "one")
    return root


def test_a_clean_checkout_gives_its_commit(repo):
    assert code_revision(repo) == {
        "commit": _git(repo, "rev-parse", "HEAD"),
        "dirty": False,
        "method": "git",
    }


def test_a_changed_tracked_file_makes_it_dirty_an_untracked_one_does_not(repo):
    (repo / "notes.txt").write_text("untracked\n")
    assert code_revision(repo)["dirty"] is False
    (repo / "a.py").write_text("x = 2\n")
    assert code_revision(repo)["dirty"] is True


def test_without_the_git_program_the_commit_is_read_from_the_files(repo, monkeypatch):
    head = _git(repo, "rev-parse", "HEAD")
    with monkeypatch.context() as m:
        m.setenv("PATH", "")  # no git program to be found
        assert code_revision(repo) == {"commit": head, "dirty": None, "method": "files"}
    _git(repo, "pack-refs", "--all")  # the ref now lives in packed-refs only
    assert not (repo / ".git" / "refs" / "heads" / "main").exists()
    with monkeypatch.context() as m:
        m.setenv("PATH", "")
        assert code_revision(repo)["commit"] == head


def test_a_folder_that_is_no_checkout_gives_none(tmp_path):
    assert code_revision(tmp_path) is None


def test_an_unreadable_git_folder_never_raises(tmp_path):
    (tmp_path / ".git").mkdir()  # no HEAD
    assert code_revision(tmp_path) is None


def test_meta_records_the_code_revision_of_this_source_tree_and_callers_may_not_set_it():
    meta = new_meta({"seed": 1}, "0" * 64)
    assert "code_revision" in meta
    assert meta["code_revision"] == code_revision()
    if (provenance.source_root() / ".git").exists():
        assert len(meta["code_revision"]["commit"]) == 40
    with pytest.raises(RecordingError, match="code_revision"):
        check_meta({"code_revision": None})
