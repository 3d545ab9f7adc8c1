"""Calibration of simulated participants (issue 18): oracles on streams the model itself made.

The synthetic streams come from a point-mass hand that moves exactly as the
joystick says (a No Assist arm without dynamics), or, for an "assisted" trial,
from a robot that moves the hand towards the goal whenever it is let go: the
participant model produces the commands, so the truth is known.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from support import numerics

from study.calibrate.machine import count_mismatches, seen_of
from study.calibrate.motor import fit_motor
from study.calibrate.recovery import truth_document
from study.calibrate.rule import fit_rule, hand_on, replay
from study.calibrate.streams import TrialStream
from study.people.config import SimulatedConfig
from study.people.files import (
    CalibrationFileError,
    read_calibration,
    twin_config,
    write_calibration,
)
from study.people.population import fit_population
from study.people.simulated import SimulatedParticipant
from study.protocol import ProtocolError, parse_protocol, protocol_sha256
from study.trial.tasks import get_task
from study.trial.teleop import IDLE, InterfaceConfig, Observation

IFACE = InterfaceConfig()
DT = 0.02


def _stream(
    cfg: SimulatedConfig,
    task: str,
    start: np.ndarray,
    target: np.ndarray,
    seed: int,
    helper: float = 0.0,
    model: SimulatedParticipant | None = None,
) -> TrialStream:
    """One synthetic trial; ``helper`` > 0: a robot moving at that speed [m/s] when let go."""
    person = model or SimulatedParticipant(cfg, IFACE)
    person.reset(get_task(task), np.random.default_rng(seed))
    ee, vel = start.astype(float), np.zeros(3)
    rows: list[tuple[np.ndarray, np.ndarray, float, np.ndarray]] = []
    dist0 = float(np.linalg.norm(target - start))
    for k in range(600):
        progress = 1.0 - float(np.linalg.norm(target - ee)) / dist0
        obs = Observation(k * DT, ee, vel, False, max(0.0, progress), target)
        cmd = person.command(obs)
        u = cmd.translation
        if cmd.active:
            step = u * IFACE.max_speed * DT
        elif helper > 0 and k * DT >= cfg.delay:
            err = target - ee
            step = (
                err
                / max(float(np.linalg.norm(err)), 1e-9)
                * min(helper * DT, float(np.linalg.norm(err)))
            )
        else:
            step = np.zeros(3)
        new = ee + step
        rows.append((ee, vel, max(0.0, progress), u))
        vel, ee = (new - ee) / DT, new
        if np.linalg.norm(target - ee) < 0.02:
            break
    person.end_trial(True, assisted=helper > 0)
    e, v, p, u = (np.array(x) for x in zip(*rows, strict=True))
    n = len(u)
    return TrialStream(
        f"t{seed}",
        task,
        "bayes" if helper else "noassist",
        True,
        helper > 0,
        DT,
        e,
        v,
        np.zeros(n, bool),
        p,
        np.repeat(target[None], n, 0),
        u,
    )


def _trials(
    cfg: SimulatedConfig, n: int = 6, helper: float = 0.0, seed: int = 0
) -> list[TrialStream]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        start = np.array([0.3, 0.0, 0.45]) + rng.uniform(-0.05, 0.05, 3)
        target = np.array([0.55, 0.25, 0.2]) + rng.uniform(-0.05, 0.05, 3)
        out.append(_stream(cfg, "notepad", start, target, seed * 100 + i, helper))
    return out


def test_the_likelihood_recovers_noise_speed_and_delay_within_their_intervals() -> None:
    truth = SimulatedConfig(sigma=0.12, delay=0.24, speed=0.8, gain=2.5)
    fit = fit_motor(_trials(truth), SimulatedConfig(), IFACE.max_speed)
    for name in ("sigma", "speed", "delay"):
        est = fit.estimates[name]
        assert est.identifiable, est
        assert est.covers(getattr(truth, name)), est
    assert abs(fit.estimates["sigma"].value - 0.12) < 0.01


@pytest.mark.parametrize("style", ["direct", "arc", "cautious"])
def test_the_style_is_the_one_that_made_the_path(style: str) -> None:
    truth = SimulatedConfig(style=style, sigma=0.1, delay=0.1)
    fit = fit_motor(_trials(truth, n=3, seed=1), SimulatedConfig(), IFACE.max_speed)
    assert fit.styles == {"notepad": style}
    assert fit.style_probability["notepad"][style] > 0.99


def test_the_rule_machine_is_the_participant_model_and_the_truth_costs_nothing() -> None:
    truth = SimulatedConfig(
        sigma=0.1, delay=0.2, probe_after=0.8, patience=0.2, agree_cos=0.7, trust_rate=0.2
    )
    streams = _trials(truth, n=2, seed=2) + _trials(truth, n=3, helper=0.12, seed=3)
    on = [hand_on(s, 10) for s in streams]
    seen = [seen_of(s, truth, IFACE, 10, o) for s, o in zip(streams, on, strict=True)]
    forced, _ = count_mismatches(seen, truth, DT)
    _, open_loop = count_mismatches(seen, truth, DT, forced=False)
    model = replay(streams, truth, IFACE)
    assert [list(m) for m in model] == open_loop
    assert sum(forced) <= 2 * len(streams)  # deadband drops and their edges at most
    other = replace(truth, probe_after=1.4)
    assert sum(count_mismatches(seen, other, DT)[0]) > sum(forced) + 10


def test_the_rule_fit_covers_the_probe_time_and_patience() -> None:
    truth = SimulatedConfig(sigma=0.1, delay=0.2, probe_after=0.9, patience=0.25)
    streams = _trials(truth, n=4, seed=4)
    base = replace(truth, probe_after=0.6, patience=0.1)  # the motor part known
    fit = fit_rule(streams, base, IFACE, 10, n_random=60, restarts=2, n_local=30, n_boot=100)
    for name in ("probe_after", "patience"):
        est = fit.estimates[name]
        assert est.identifiable and est.covers(getattr(truth, name)), est
    assert not fit.estimates["agree_cos"].identifiable  # No Assist: the robot never helps


def test_a_calibration_file_round_trips_to_its_twin(tmp_path: Path) -> None:
    truth = SimulatedConfig(sigma=0.2, delay=0.3, styles={"tape": "arc"}, probe_after=1.2)
    doc = truth_document("P07", truth)
    path = write_calibration(doc, tmp_path / "P07.json")
    back = read_calibration(path)
    assert twin_config(back, SimulatedConfig()) == truth
    doc["parameters"]["sigma"]["identifiable"] = False  # not identified: the base's value
    assert twin_config(doc, SimulatedConfig()).sigma == SimulatedConfig().sigma


def test_bad_calibration_files_name_the_file_and_key(tmp_path: Path) -> None:
    with pytest.raises(CalibrationFileError, match="no such file"):
        read_calibration(tmp_path / "missing.json")
    doc = truth_document("P01", SimulatedConfig())
    doc["config"]["sigma"] = -1.0
    bad = write_calibration(doc, tmp_path / "bad.json")
    with pytest.raises(CalibrationFileError, match=r"bad\.json: config: .*sigma"):
        read_calibration(bad)
    (tmp_path / "other.json").write_text('{"format": "x"}')
    with pytest.raises(CalibrationFileError, match="format"):
        read_calibration(tmp_path / "other.json")


def _protocol(files: list[str], draw: str = "twins", count: int = 3) -> dict[str, object]:
    return {
        "study": "cal",
        "version": "1",
        "seed": 1,
        "participants": {
            "simulated": {
                "count": count,
                "sigma": 0.07,
                "calibrated": {"files": files, "draw": draw},
            }
        },
        "phases": [
            {"name": "a", "tasks": ["notepad"], "conditions": ["noassist"], "trials_per_task": 1}
        ],
    }


def test_a_protocol_names_calibrated_people_and_a_missing_file_by_key_path(
    tmp_path: Path,
) -> None:
    people = [SimulatedConfig(sigma=s, delay=d) for s, d in ((0.1, 0.2), (0.2, 0.3))]
    for i, cfg in enumerate(people):
        write_calibration(truth_document(f"P{i}", cfg), tmp_path / f"P{i}.json")
    source = str(tmp_path / "p.yaml")
    proto = parse_protocol(_protocol(["P0.json", "P1.json"]), source)
    spec = proto.participants.simulated
    assert spec is not None
    assert [spec.config(seed=9, index=i).sigma for i in range(3)] == [0.1, 0.2, 0.1]
    again = parse_protocol(proto.model_dump(mode="json"), "meta.json")  # no files needed
    assert protocol_sha256(again) == protocol_sha256(proto)
    with pytest.raises(ProtocolError) as err:
        parse_protocol(_protocol(["P0.json", "nope.json"]), source)
    assert "participants.simulated.calibrated.files[1]" in str(err.value)
    assert "nope.json" in str(err.value)


def test_population_draws_are_fixed_by_the_seed_and_stay_in_range(tmp_path: Path) -> None:
    docs = [
        truth_document(f"P{i}", SimulatedConfig(sigma=s, styles={"tape": st}))
        for i, (s, st) in enumerate(((0.1, "arc"), (0.15, "direct"), (0.2, "arc")))
    ]
    pop = fit_population(docs)
    base = SimulatedConfig()
    a = [pop.draw(np.random.default_rng(s), base) for s in range(20)]
    assert a == [pop.draw(np.random.default_rng(s), base) for s in range(20)]
    sigmas = {c.sigma for c in a}
    assert len(sigmas) == 20 and all(0.0 <= s <= 1.0 for s in sigmas)
    assert {c.styles["tape"] for c in a} <= {"arc", "direct"}


def test_protocols_without_calibrated_people_dump_and_hash_as_before() -> None:
    proto = parse_protocol({**_protocol([]), "participants": {"simulated": {"count": 1}}})
    assert "calibrated" not in proto.model_dump(mode="json")["participants"]["simulated"]


STREAM_GOLDEN = Path(__file__).parent / "data" / "participant_stream_golden.npz"
"""The default participant's synthetic streams below, written once by main's participant
(before the parameter table) and compared exactly (pure NumPy, no physics)."""


def test_default_participants_command_exactly_as_on_main() -> None:
    numerics.require_pinned()
    golden = np.load(STREAM_GOLDEN)
    for i, cfg in enumerate(
        (SimulatedConfig(), SimulatedConfig(style="arc", sigma=0.2, trust_rate=0.3))
    ):
        person = SimulatedParticipant(cfg, IFACE)
        for helper in (0.0, 0.12):
            start, target = np.array([0.3, 0.0, 0.45]), np.array([0.55, 0.25, 0.2])
            a = _stream(cfg, "notepad", start, target, 5, helper, model=person)
            np.testing.assert_array_equal(a.u, golden[f"{i}/{helper}/u"])
            np.testing.assert_array_equal(a.ee, golden[f"{i}/{helper}/ee"])
    assert IDLE.translation.sum() == 0
