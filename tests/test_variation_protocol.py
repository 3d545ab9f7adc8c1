"""The variation settings in a protocol: hashes of protocols without them, bounds, overrides."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from study.people.table import COURSE, SPREADS
from study.protocol import (
    ProtocolError,
    load_protocol,
    parse_protocol,
    protocol_sha256,
    with_overrides,
)

SMOKE = Path(__file__).resolve().parent.parent / "protocols" / "smoke.yaml"


def _smoke_with(**settings: float) -> dict:
    data = yaml.safe_load(SMOKE.read_text())
    data["participants"]["simulated"].update(settings)
    return data


def test_settings_at_their_defaults_leave_the_protocol_and_its_hash_as_before() -> None:
    plain = load_protocol(SMOKE)
    explicit = parse_protocol(
        _smoke_with(**{name: 0.0 for name in SPREADS + COURSE if name != "practice_rate"})
    )
    assert protocol_sha256(explicit) == protocol_sha256(plain)
    dumped = plain.model_dump()["participants"]["simulated"]
    assert not set(SPREADS + COURSE) & set(dumped)


def test_a_setting_that_is_on_is_kept_and_reaches_the_participant() -> None:
    on = with_overrides(load_protocol(SMOKE), **{"participants.simulated.speed_cv": 0.1})
    assert on.model_dump()["participants"]["simulated"]["speed_cv"] == 0.1
    assert protocol_sha256(on) != protocol_sha256(load_protocol(SMOKE))
    sim = on.participants.simulated
    assert sim is not None and sim.config(seed=1, index=0).speed_cv == 0.1


@pytest.mark.parametrize(
    ("key", "value", "bound"),
    [("speed_cv", 0.6, "0.5"), ("hesitation", -0.1, "0"), ("fatigue_rate", 0.2, "0.1")],
)
def test_out_of_bounds_settings_name_their_key(key: str, value: float, bound: str) -> None:
    with pytest.raises(ProtocolError) as info:
        parse_protocol(_smoke_with(**{key: value}), "x.yaml")
    assert f"participants.simulated.{key}" in str(info.value) and bound in str(info.value)
