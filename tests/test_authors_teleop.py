"""The authors' teleoperation as a switch: their per-axis mapping by hand, no change by default."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from study.protocol import ProtocolError, parse_protocol, protocol_sha256
from study.trial.teleop import (
    InterfaceConfig,
    JoystickCommand,
    interface_config,
    joystick_to_joint,
)

ROOT = Path(__file__).resolve().parents[1]
SOURCE = "protocols/x.yaml"


class _Arm:
    """Records what the mapping asks of the arm."""

    home_orientation = np.array([1.0, 0.0, 0.0, 0.0])

    def __init__(self) -> None:
        self.calls: list[dict[str, Any]] = []

    def cartesian_to_joint(self, v: np.ndarray, **kw: Any) -> np.ndarray:
        self.calls.append({"v": np.array(v), **kw})
        return np.arange(7.0)


def _protocol(interface: dict[str, Any] | None) -> dict[str, Any]:
    raw: dict[str, Any] = {
        "study": "t",
        "version": "1",
        "participants": {"simulated": {"count": 1}},
        "phases": [
            {
                "name": "p",
                "tasks": ["notepad"],
                "conditions": ["noassist"],
                "trials_per_task": 1,
            }
        ],
    }
    if interface is not None:
        raw["interface"] = interface
    return raw


def test_the_authors_mapping_zeroes_each_axis_inside_its_deadband_and_scales_the_rest() -> None:
    arm = _Arm()
    config = interface_config("authors")
    out = joystick_to_joint(arm, JoystickCommand(translation=[0.05, -0.5, 1.0]), config)  # type: ignore[arg-type]
    # x (0.05) is inside the 0.1 deadband; y and z pass unchanged, times 0.1 m/s:
    # v = (0, -0.05, 0.1) m/s, no rotation correction, no posture pull
    assert np.allclose(arm.calls[0]["v"], [0.0, -0.05, 0.1])
    assert arm.calls[0]["orientation_gain"] == 0.0 and arm.calls[0]["posture_gain"] == 0.0
    assert np.array_equal(out, np.arange(7.0))
    # every axis inside the deadband: idle, the arm is not asked
    idle = joystick_to_joint(arm, JoystickCommand(translation=[0.09, -0.09, 0.0]), config)  # type: ignore[arg-type]
    assert np.array_equal(idle, np.zeros(7)) and len(arm.calls) == 1
    # just at the deadband an axis counts (their test is |u| < 0.1)
    joystick_to_joint(arm, JoystickCommand(translation=[0.1, 0.0, 0.0]), config)  # type: ignore[arg-type]
    assert np.allclose(arm.calls[1]["v"], [0.01, 0.0, 0.0])
    # sari's mapping keeps small axes and scales by 0.15 m/s, with its gains
    joystick_to_joint(arm, JoystickCommand(translation=[0.05, -0.5, 1.0]), InterfaceConfig())  # type: ignore[arg-type]
    assert np.allclose(arm.calls[2]["v"], [0.0075, -0.075, 0.15])
    assert arm.calls[2]["posture_gain"] == 1.0 and arm.calls[2]["orientation_gain"] == 2.0


def test_on_the_arm_the_authors_mapping_follows_the_translation_without_turning_the_hand() -> None:
    from robot.panda import Panda

    with Panda(visuals=False) as panda:
        a = joystick_to_joint(
            panda,
            JoystickCommand(translation=np.array([0.5, 0.05, -1.0])),
            interface_config("authors"),
        )
        twist = panda.jacobian("ee") @ a
    assert np.allclose(twist[:3], [0.05, 0.0, -0.1], atol=1e-6)
    assert np.allclose(twist[3:], 0.0, atol=1e-6)


def test_the_default_mapping_leaves_every_protocol_and_its_interface_as_it_was() -> None:
    for name in ("paper.yaml", "paper_authors.yaml", "ablation.yaml", "smoke.yaml", "demo.yaml"):
        raw = yaml.safe_load((ROOT / "protocols" / name).read_text())
        protocol = parse_protocol(raw, name)
        assert "mapping" not in protocol.model_dump()["interface"]
        explicit = {**raw, "interface": {**raw.get("interface", {}), "mapping": "sari"}}
        again = parse_protocol(explicit, name)
        assert protocol_sha256(again) == protocol_sha256(protocol)
        assert again.interface.config() == protocol.interface.config()
    assert parse_protocol(_protocol(None), SOURCE).interface.config() == InterfaceConfig()


def test_the_authors_mapping_is_named_in_the_protocol_at_their_speed() -> None:
    protocol = parse_protocol(_protocol({"mapping": "authors"}), SOURCE)
    assert protocol.model_dump()["interface"] == {"max_speed": 0.1, "mapping": "authors"}
    assert protocol.interface.config() == InterfaceConfig(
        max_speed=0.1, orientation_gain=0.0, posture_gain=0.0, axis_deadband=0.1
    )
    faster = parse_protocol(_protocol({"mapping": "authors", "max_speed": 0.2}), SOURCE)
    assert faster.interface.config().max_speed == 0.2


@pytest.mark.parametrize(
    ("interface", "expected"),
    [
        (
            {"mapping": "theirs"},
            "interface.mapping: unknown mapping 'theirs' (known: sari, authors)",
        ),
        ({"mapping": 1}, "interface.mapping"),
    ],
)
def test_validate_refuses_a_bad_mapping_naming_its_key_path(
    interface: dict[str, Any], expected: str
) -> None:
    with pytest.raises(ProtocolError) as info:
        parse_protocol(_protocol(interface), SOURCE)
    assert f"{SOURCE}: {expected}" in str(info.value), str(info.value)
