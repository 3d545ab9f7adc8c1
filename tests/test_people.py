"""The participant's parameter table: every reader follows it, and a changed row is seen by all.

The table (:data:`study.people.table.PARAMETERS`) is the one place of each
participant parameter's default, valid values, plausible range, calibration
search range, population clip range and recovery draw range. These tests hold
each reader to it, and change rows (in a fresh interpreter, before anything
reads the table) to see the protocol schema, the config, the plausible bounds,
the fitter, the population and the recovery follow.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from study.calibrate.recovery import MOTOR_DRAWS, draw_truth
from study.calibrate.rule import RANGES, draw_rule
from study.errors import StudyError
from study.people.config import SimulatedConfig
from study.people.parameter import Interval
from study.people.population import BOUNDS as POPULATION
from study.people.table import (
    JOINT_CHECKS,
    MOTOR_DRAW_ORDER,
    OMITTED_WHEN_DEFAULT,
    PARAMETERS,
    SEARCH_ORDER,
    out_of_range,
)
from study.protocol.bounds import BOUNDS
from study.protocol.participants import SimulatedSpec

ROOT = Path(__file__).resolve().parents[1]


def test_the_config_has_one_field_per_row_in_table_order_with_its_default() -> None:
    numeric = [f for f in fields(SimulatedConfig) if f.name not in ("style", "styles")]
    assert [f.name for f in numeric] == list(PARAMETERS)
    config = SimulatedConfig()
    for name, row in PARAMETERS.items():
        assert getattr(config, name) == row.default, name


def test_the_schema_has_one_field_per_row_with_its_default_and_meaning() -> None:
    schema = SimulatedSpec.model_fields
    numeric = [n for n in schema if n not in ("count", "style", "styles", "style_pool")]
    assert numeric == [*PARAMETERS, "calibrated"]
    for name, row in PARAMETERS.items():
        assert schema[name].default == row.default, name
        assert schema[name].description == row.meaning, name


def test_the_other_readers_hold_the_rows_ranges() -> None:
    prefix = "participants.simulated."
    for name, row in PARAMETERS.items():
        bound = BOUNDS[prefix + name]
        assert (bound.low, bound.high, bound.usual, bound.unit) == (
            row.plausible.low,
            row.plausible.high,
            row.usual,
            row.unit,
        )
    assert list(RANGES) == list(SEARCH_ORDER)
    assert RANGES == {n: PARAMETERS[n].search for n in SEARCH_ORDER}
    assert list(MOTOR_DRAWS) == list(MOTOR_DRAW_ORDER)
    assert MOTOR_DRAWS == {n: PARAMETERS[n].draw for n in MOTOR_DRAW_ORDER}
    # the population clips a rule parameter to its search range, a motor one to its clip range
    assert POPULATION["probe_after"] == PARAMETERS["probe_after"].search
    assert POPULATION["gain"] == PARAMETERS["gain"].clip


def test_the_readers_values_are_the_ones_before_the_table() -> None:
    # the five places held these numbers before they were read from the table
    assert RANGES["probe_after"] == (0.2, 2.0) and RANGES["agree_cos"] == (0.3, 0.98)
    assert MOTOR_DRAWS == {
        "sigma": (0.03, 0.25),
        "delay": (0.06, 0.4),
        "deadband": (0.0, 0.15),
        "speed": (0.5, 1.0),
        "gain": (1.0, 4.0),
    }
    assert POPULATION["sigma"] == (0.0, 1.0) and POPULATION["speed"] == (0.05, 1.0)
    assert len(POPULATION) == 5 + len(RANGES)
    assert OMITTED_WHEN_DEFAULT == (
        "speed_cv",
        "delay_cv",
        "via_sd",
        "lateral_sd",
        "hesitation",
        "practice_gain",
        "practice_rate",
        "fatigue_onset",
        "fatigue_rate",
    )


@given(st.sampled_from(sorted(PARAMETERS)), st.floats(-5, 5))
def test_the_config_refuses_exactly_what_the_row_calls_invalid(name: str, value: float) -> None:
    values = {n: p.default for n, p in PARAMETERS.items()} | {name: value}
    if name == "probe_after":  # keep the joint check about the value under test
        values["probe_max"] = max(values["probe_max"], value)
    bad = out_of_range(values)
    try:
        SimulatedConfig(**values)
        refused = False
    except StudyError:
        refused = True
    assert refused == bool(bad)
    if name not in JOINT_CHECKS:
        assert refused == (not PARAMETERS[name].valid.holds(value))


def test_an_interval_holds_its_ends_as_written() -> None:
    assert Interval(0, 1, high_open=True).holds(0) and not Interval(0, 1, high_open=True).holds(1)
    assert not Interval(0, 1, low_open=True).holds(0)
    assert Interval(0, 1, low_open=True).constraints() == {"gt": 0, "le": 1}
    assert Interval().holds(math.nan)  # no bound: nothing checked (a protocol refuses nan)


_CHANGED = """
import json, sys
from dataclasses import replace
import numpy as np
import study.people.table as t
from study.people.parameter import Interval

rows = t.PARAMETERS
rows["sigma"] = replace(rows["sigma"], default=0.15, draw=(0.05, 0.2))
rows["gain"] = replace(rows["gain"], valid=Interval(0.1, 50.0))
rows["probe_after"] = replace(rows["probe_after"], search=(0.3, 1.5))
rows["delay"] = replace(rows["delay"], clip=(0.0, 0.4))

from study.calibrate.recovery import MOTOR_DRAWS
from study.calibrate.rule import RANGES, draw_rule
from study.errors import StudyError
from study.people.config import SimulatedConfig
from study.people.population import BOUNDS as POPULATION
from study.protocol import ProtocolError, parse_protocol

base = json.loads(sys.argv[1])
sim = base["participants"]["simulated"]
out = {}
protocol = parse_protocol(base)
out["schema_default"] = protocol.participants.simulated.sigma
out["config_default"] = SimulatedConfig().sigma
out["protocol_config"] = protocol.participants.simulated.config(seed=1, index=0).sigma
for gain in (0.08, 0.6):
    try:
        parse_protocol({**base, "participants": {"simulated": {**sim, "gain": gain}}})
        out[f"gain {gain}"] = "accepted"
    except ProtocolError as exc:
        out[f"gain {gain}"] = str(exc)
try:
    SimulatedConfig(gain=0.08)
    out["config gain 0.08"] = "accepted"
except StudyError as exc:
    out["config gain 0.08"] = str(exc)
out["search"] = list(RANGES["probe_after"])
rng = np.random.default_rng(0)
out["rule_draws"] = [draw_rule(rng)["probe_after"] for _ in range(200)]
out["motor_draw"] = list(MOTOR_DRAWS["sigma"])
out["clip"] = list(POPULATION["delay"])
print(json.dumps(out))
"""


def _smoke_without_sigma() -> dict[str, object]:
    import yaml

    data = yaml.safe_load((ROOT / "protocols" / "smoke.yaml").read_text())
    data["participants"]["simulated"].pop("sigma")
    return data


def test_a_changed_row_is_seen_by_the_schema_the_config_and_calibration() -> None:
    proc = subprocess.run(
        [sys.executable, "-c", _CHANGED, json.dumps(_smoke_without_sigma())],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    # sigma's default: the schema, the config and the protocol's participant take it
    assert out["schema_default"] == out["config_default"] == out["protocol_config"] == 0.15
    # gain's valid values [0.1, 50]: 0.08 (plausible, in [0.05, 100]) is refused, naming
    # the key and the bound; 0.6 is accepted; the config refuses 0.08 too
    assert "participants.simulated.gain" in out["gain 0.08"]
    assert "greater than or equal to 0.1" in out["gain 0.08"]
    assert out["gain 0.6"] == "accepted"
    assert "out of range: gain" in out["config gain 0.08"]
    # calibration: the fitter searches, and the recovery draws, the new ranges
    assert out["search"] == [0.3, 1.5]
    assert 0.3 <= min(out["rule_draws"]) and max(out["rule_draws"]) <= 1.5
    assert out["motor_draw"] == [0.05, 0.2]
    assert out["clip"] == [0.0, 0.4]


def test_draws_stay_inside_the_rows_ranges() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        rule = draw_rule(rng)
        for name, (lo, hi) in RANGES.items():
            assert lo <= rule[name] <= hi, name
        truth = draw_truth(rng)
        for name, (lo, hi) in MOTOR_DRAWS.items():
            assert lo <= getattr(truth, name) <= hi, name


@pytest.mark.parametrize("name", sorted(PARAMETERS))
def test_every_row_is_complete(name: str) -> None:
    row = PARAMETERS[name]
    assert row.unit and row.meaning and row.why and row.plausible_why
    assert row.group in ("motor", "rule", "style", "trust", "spread", "course")
    lo, hi = row.usual
    assert row.plausible.low <= lo <= hi <= row.plausible.high
