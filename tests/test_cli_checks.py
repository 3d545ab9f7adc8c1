"""The command line checks before it acts: numbers, run folders, the reach; one line each."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from study.cli import build_parser, main
from study.commands.flags import DEFAULT_WORKERS

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "protocols" / "smoke.yaml"


def _error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """The one stderr line of a refused command (exit status 2)."""
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sari: error: "), lines
    return lines[0]


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        (["trial", "--task", "cup", "--fps", "0"], ["--fps", "(0, 120] frames/s"]),
        (["trial", "--task", "cup", "--sigma", "-1"], ["--sigma", "participants.simulated.sigma"]),
        (["trial", "--task", "cup", "--max-speed", "100"], ["--max-speed", "[0.005, 2] m/s"]),
        (["trial", "--task", "cup", "--delay", "10"], ["--delay", "[0, 5] s"]),
        (["trial", "--task", "cup", "--speed", "100"], ["--max-speed", "deflection"]),
        (["trial", "--task", "cup", "--sigma", "nan"], ["--sigma", "finite"]),
        (["replay", "x", "--trial", "a", "--gif", "a.gif", "--speed", "2"], ["--rate"]),
        (["render", "--width", "0"], ["--width", "pixels"]),
        (["sweep", str(SMOKE), "--n", "2", "--studies", "0"], ["--studies"]),
    ],
)
def test_a_number_that_cannot_be_meant_is_refused_in_one_line(
    capsys: pytest.CaptureFixture[str], argv: list[str], needles: list[str]
) -> None:
    line = _error(capsys, argv)
    for needle in needles:
        assert needle in line


def test_an_unusual_flag_is_warned_on(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import study.commands.sim as sim

    monkeypatch.setattr(sim, "render", lambda args: 0)  # the check runs before the command
    assert main(["render", "--width", "3000", "--out", str(tmp_path / "x.png")]) == 0
    assert "sari: warning: --width: 3000 pixels is unusual" in capsys.readouterr().err


def test_version_names_the_package_version(capsys: pytest.CaptureFixture[str]) -> None:
    from importlib.metadata import version

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"sari {version('sari-study')}"


def test_every_workers_option_has_the_one_default() -> None:
    parser = build_parser()
    seen = {}
    for action in parser._subparsers._group_actions:  # type: ignore[union-attr]
        for name, sub in action.choices.items():  # type: ignore[union-attr]
            for a in sub._actions:
                if "--workers" in a.option_strings:
                    seen[name] = a.default
    assert {"run", "resume", "demo", "experiment", "tune", "power", "sweep"} <= set(seen)
    assert set(seen.values()) == {DEFAULT_WORKERS}


@pytest.mark.parametrize(
    "extra",
    [["--seed", "-5"], ["--workers", "0"], ["--participants", "0"], ["--participants", "20000"]],
)
def test_run_checks_its_arguments_before_it_creates_anything(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, extra: list[str]
) -> None:
    out = tmp_path / "run"
    line = _error(capsys, ["run", str(SMOKE), "--out", str(out), *extra])
    assert extra[0] in line or "participants.simulated.count" in line
    assert not out.exists()


@pytest.mark.parametrize(
    ("scene", "needle"),
    [
        ("scene: {cup: {x: 5.0}}", "scene.cup.x"),
        ("scene: {cup: {x: 0.42, y: 0.30}}", "notepad and cup overlap"),
        ("scene: {approach_height: -1}", "scene.approach_height"),
        ("interface: {max_speed: .inf}", "interface.max_speed"),
        # on the table and clear of the others, but out of the arm's reach: needs the arm
        ("scene: {soup_can: {x: 0.95, y: 0.75}}", "not reachable"),
    ],
)
def test_validate_refuses_what_run_would_crash_on_and_run_writes_nothing(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, scene: str, needle: str
) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(SMOKE.read_text().replace("seed: 0\n", f"seed: 0\n{scene}\n", 1))
    assert needle in _error(capsys, ["validate", str(path)])
    out = tmp_path / "run"
    assert needle in _error(capsys, ["run", str(path), "--out", str(out), "--workers", "1"])
    assert not out.exists()


def test_validate_prints_warnings_for_unusual_values(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(SMOKE.read_text().replace("sigma: 0.1", "sigma: 0.8"))
    assert main(["validate", str(path)]) == 0
    out = capsys.readouterr().out
    assert "warning: participants.simulated.sigma: 0.8 full deflection is unusual" in out
    assert out.strip().endswith("valid (1 warning(s))")


def _fake_run(calls: list[Path]):  # type: ignore[no-untyped-def]
    def run(protocol, out, *args, **kwargs):  # type: ignore[no-untyped-def]
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "meta.json").write_text("{}")
        calls.append(out)
        return out

    return run


def test_a_folder_holding_a_run_names_resume_and_force(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import study.commands.study as commands
    import study.run.runner as runner

    calls: list[Path] = []
    monkeypatch.setattr(runner, "run", _fake_run(calls))
    monkeypatch.setattr(commands, "_count", lambda folder: 0)
    out = tmp_path / "run"
    argv = ["run", str(SMOKE), "--out", str(out), "--workers", "1"]
    assert main(argv) == 0
    (out / "left_over.txt").write_text("from the first run")
    line = _error(capsys, argv)
    assert f"sari resume {out}" in line and "--force" in line
    assert (out / "left_over.txt").is_file() and len(calls) == 1
    assert main([*argv, "--force"]) == 0
    assert not (out / "left_over.txt").exists() and len(calls) == 2
    assert "trials recorded: 0 of 40 planned" in capsys.readouterr().out


def test_replay_takes_the_participant_in_the_trial_id(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import study.replay as replay
    from study.commands.export import replay as command

    asked = {}

    def load_trial(run, trial, participant):  # type: ignore[no-untyped-def]
        asked.update(trial=trial, participant=participant)
        raise SystemExit(0)

    monkeypatch.setattr(replay, "load_trial", load_trial)
    args = argparse.Namespace(run="r", trial="S02/learn-004", participant=None, gif="a.gif")
    args.gui = False
    with pytest.raises(SystemExit):
        command(args)
    assert asked == {"trial": "learn-004", "participant": "S02"}


def test_sweep_reads_numbers_as_written_and_refuses_the_implausible(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from study.studies.grid import parse_vary

    assert parse_vary("sigma=5e-2,1e-1") == ("participants.simulated.sigma", [0.05, 0.1])
    out = tmp_path / "sweep"
    argv = ["sweep", str(SMOKE), "--vary", "interface.max_speed=0.1,1e9", "--n", "2"]
    line = _error(capsys, [*argv, "--out", str(out)])
    assert "interface.max_speed: 1000000000 m/s is outside [0.005, 2] m/s" in line
    assert not out.exists()
