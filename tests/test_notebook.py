from __future__ import annotations

import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from support.smoke_run import ROOT

NOTEBOOK = ROOT / "analysis" / "examples" / "study.ipynb"


@pytest.fixture(scope="module")
def executed(smoke_run: Path) -> nbformat.NotebookNode:
    run = smoke_run
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    # Which Python runs the kernel: it must be this one (the venv's ipykernel).
    # One string in one write: the kernel may flush print's separate pieces as separate outputs.
    notebook.cells.append(
        nbformat.v4.new_code_cell("import sys; sys.stdout.write(f'kernel: {sys.executable}\\n')")
    )
    mp = pytest.MonkeyPatch()
    mp.setenv("SARI_RUN", str(run))
    try:
        NotebookClient(
            notebook,
            kernel_name="python3",
            timeout=300,
            resources={"metadata": {"path": str(ROOT)}},
        ).execute()
    finally:
        mp.undo()
    return notebook


def _outputs(notebook: nbformat.NotebookNode) -> list[dict]:
    return [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]


def _text(notebook: nbformat.NotebookNode) -> str:
    parts = []
    for output in _outputs(notebook):
        parts.append(output.get("text", ""))
        parts.append(output.get("data", {}).get("text/plain", ""))
        parts.append(output.get("data", {}).get("text/html", ""))
    return "\n".join(parts)


def test_the_stored_notebook_has_no_outputs() -> None:
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(notebook)
    assert not _outputs(notebook)


def test_the_notebook_runs_without_an_error(executed: nbformat.NotebookNode) -> None:
    errors = [o for o in _outputs(executed) if o.output_type == "error"]
    assert not errors, errors
    assert not [o for o in _outputs(executed) if o.get("name") == "stderr" and "Error" in o.text]
    assert f"kernel: {sys.executable}" in _text(executed)


def test_the_notebook_shows_the_run_the_effort_and_the_hypotheses(
    executed: nbformat.NotebookNode,
) -> None:
    text = _text(executed)
    assert "run sari-smoke-run: study smoke, seed 1, 2 participants, 40 trials" in text
    assert "phases: known_demos, known, learn, revisit" in text
    for column in ("phase", "condition", "mean", "success_rate"):
        assert column in text  # the effort table
    for hypothesis in ("H1", "H2", "H3"):
        assert f"{hypothesis}: not evaluable" in text  # two participants: nothing testable
    assert "Likert: not evidence" in text  # synthetic answers
    assert "plan sha256" in text and "participants complete, the plan needs" in text
    assert "survey answers are synthetic" in text


def test_the_notebook_rebuilds_the_figures(executed: nbformat.NotebookNode) -> None:
    images = [o for o in _outputs(executed) if "image/png" in o.get("data", {})]
    # effort, learning curve, beta, trajectories, Likert
    assert len(images) == 5
    for image in images:
        assert len(image["data"]["image/png"]) > 10_000


def test_the_notebook_reads_the_run_from_sari_run() -> None:
    source = "\n".join(c.source for c in nbformat.read(NOTEBOOK, as_version=4).cells)
    assert 'os.environ.get("SARI_RUN", "runs/demo")' in source
