"""Small, seeded versions of the paper's simulations: the direction of each claim."""

import json
from pathlib import Path

import pytest

from analysis.figures import experiment_figure, save
from study.cli import main
from study.experiments.suite import check_claims, run_experiment


@pytest.fixture(scope="module")
def recognition() -> dict:
    return run_experiment("recognition", seeds=1, workers=1, quick=True)


def test_recognition_the_latent_finishes_the_reach_and_dagger_does_not(recognition: dict) -> None:
    err = recognition["final_error_m"]
    for n in ("3", "5"):
        assert err["sari"][n] < 0.05  # within 5 cm of the goal, on its own
        assert err["sari"][n] < 0.5 * err["dagger"][n]


def test_return_the_discriminator_keeps_control_on_a_seen_skill() -> None:
    table = run_experiment("return", seeds=1, workers=1, quick=True)
    assert table["mean_beta"]["sari"] >= 0.5
    assert len(table["beta"]["sari"]) > 50


def test_new_tasks_help_on_the_seen_task_and_stay_out_of_the_new_one() -> None:
    table = run_experiment("new-tasks", seeds=1, workers=1, quick=True)
    eff = table["effort"]
    for s in ("0.05", "0.3"):
        assert eff["seen"]["sari"][s] < 0.8 * eff["seen"]["noassist"][s]
        assert eff["new"]["sari"][s] < 1.25 * eff["new"]["noassist"][s]


def test_claims_and_figures_come_from_the_table(recognition: dict, tmp_path: Path) -> None:
    claims = check_claims(recognition)
    assert claims["sari_below_dagger_at_3"] == (
        recognition["final_error_m"]["sari"]["3"] < recognition["final_error_m"]["dagger"]["3"]
    )
    png = save(experiment_figure(recognition), tmp_path / "e1.png")
    assert png.stat().st_size > 10_000


def test_the_experiment_command_writes_a_table_and_a_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(
        [
            "experiment",
            "return",
            "--seeds",
            "1",
            "--workers",
            "1",
            "--quick",
            "--json",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((tmp_path / "return.json").read_text())
    assert printed["mean_beta"] == written["mean_beta"]
    assert (tmp_path / "return.png").stat().st_size > 10_000


def test_an_unknown_experiment_is_refused() -> None:
    from study.errors import UsageError

    with pytest.raises(UsageError, match="known: recognition, return, new-tasks"):
        run_experiment("fridge")
