"""Plausibility bounds with units: every number finite and bounded; YAML numbers as written."""

from __future__ import annotations

import math
import typing
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

from robot.layout import OBJECTS, SceneConfig
from study.protocol import ProtocolError, load_protocol, with_overrides
from study.protocol.base import StrictModel
from study.protocol.bounds import BOUNDS, MAX_TRIALS, Bound, bound_of, markdown_table
from study.protocol.errors import format_path
from study.protocol.loader import yaml_value
from study.protocol.participants import SimulatedSpec
from study.protocol.plausible import numbers, template, unusual
from study.protocol.schema import Protocol

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "protocols" / "smoke.yaml"


@pytest.fixture(scope="module")
def smoke() -> Protocol:
    return load_protocol(SMOKE)


def _write(tmp_path: Path, top: str = "", simulated: str = "") -> Path:
    """smoke.yaml with extra top-level lines and extra participants.simulated lines."""
    text = SMOKE.read_text()
    text = text.replace("seed: 0\n", f"seed: 0\n{top}\n", 1)
    text = text.replace("    count: 2\n", f"    count: 2\n{simulated}", 1)
    path = tmp_path / "p.yaml"
    path.write_text(text)
    return path


# ------------------------------------------------------------------ numbers as people write them


@pytest.mark.parametrize(
    ("written", "value"), [("5e-2", 0.05), ("1e9", 1e9), ("1.0e9", 1e9), ("+1E-3", 0.001)]
)
def test_yaml_reads_exponent_numbers_as_floats(written: str, value: float) -> None:
    got = yaml_value(written)
    assert isinstance(got, float) and got == value


@settings(max_examples=200, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False))
def test_every_float_python_writes_reads_back_as_that_float(x: float) -> None:
    # the oracle is Python's own float parser: repr writes 1e-05, 1e+16, 0.1, -0.0...
    assert yaml_value(repr(x)) == x and isinstance(yaml_value(repr(x)), float)


@given(st.integers(min_value=-(10**18), max_value=10**18))
def test_integers_stay_integers(n: int) -> None:
    got = yaml_value(str(n))
    assert got == n and isinstance(got, int)


def test_a_protocol_accepts_sigma_5e_2(tmp_path: Path) -> None:
    path = _write(tmp_path)
    path.write_text(path.read_text().replace("sigma: 0.1", "sigma: 5e-2"))
    sim = load_protocol(path).participants.simulated
    assert sim is not None and sim.sigma == 0.05


# ------------------------------------------------------------------ the examples


@pytest.mark.parametrize(
    ("top", "simulated", "key", "needle"),
    [
        ("interface: {max_speed: 1e9}", "", "interface.max_speed", "[0.005, 2] m/s"),
        ("interface: {max_speed: 100}", "", "interface.max_speed", "[0.005, 2] m/s"),
        ("interface: {max_speed: .inf}", "", "interface.max_speed", "finite"),
        ("", "    delay: 10\n", "participants.simulated.delay", "[0, 5] s"),
        ("", "    sigma_x: 1\n", "participants.simulated", "unknown key 'sigma_x'"),
        ("", "    agree_speed: 1000000\n", "participants.simulated.agree_speed", "[0, 10]"),
        ("", "    arc_rise: -5\n", "participants.simulated.arc_rise", "[0, 0.6] m"),
        ("", "    cautious_height: -3\n", "participants.simulated.cautious_height", "[0, 0.6] m"),
        ("", "    deadband: 0.5\n    speed: 0.3\n", "participants.simulated.speed", "deadband"),
        ("", "    deadband: 0\n    speed: 0.001\n", "participants.simulated.speed", "m/s"),
        ("scene: {cup: {x: 5.0}}", "", "scene.cup.x", "[-3, 3] m"),
        ("scene: {cup: {x: 0.99, y: 0.0}}", "", "scene", "not entirely on the table"),
        ("scene: {cup: {x: 0.42, y: 0.30}}", "", "scene", "notepad and cup overlap"),
        ("scene: {approach_height: -1}", "", "scene.approach_height", "[0, 0.3] m"),
        ("scene: {cup: {yaw: 180}}", "", "scene.cup.yaw", "rad"),
        ("scene: {table_x: [1.0, -0.3]}", "", "scene.table_x", "low < high"),
        ("seed: .nan", "", "seed", "finite"),
    ],
)
def test_implausible_protocols_get_one_line_naming_the_key(
    tmp_path: Path, top: str, simulated: str, key: str, needle: str
) -> None:
    path = _write(tmp_path, top.replace("seed: .nan", ""), simulated)
    if top.startswith("seed:"):
        path.write_text(path.read_text().replace("seed: 0\n", "seed: .nan\n", 1))
    with pytest.raises(ProtocolError) as err:
        load_protocol(path)
    message = str(err.value)
    assert "\n" not in message
    assert err.value.path == key, message
    assert needle in message


def test_a_billion_participants_are_refused_with_the_cap(tmp_path: Path) -> None:
    path = _write(tmp_path)
    path.write_text(path.read_text().replace("count: 2", "count: 1000000000"))
    with pytest.raises(ProtocolError, match=r"\[1, 10000\] participants") as err:
        load_protocol(path)
    assert err.value.path == "participants.simulated.count"


def test_total_trials_are_capped(smoke: Protocol) -> None:
    long = with_overrides(smoke, **{"phases.learn.trials_per_task": 1000})
    per = long.trials_per_participant
    count = MAX_TRIALS // per + 1
    assert count <= BOUNDS["participants.simulated.count"].high  # the count alone is plausible
    with pytest.raises(ProtocolError, match=f"cap of {MAX_TRIALS} trials"):
        with_overrides(long, **{"participants.simulated.count": count})
    with_overrides(long, **{"participants.simulated.count": MAX_TRIALS // per})


# ------------------------------------------------------------------ the mechanism, in general


def _numeric(annotation: object) -> bool:
    args = typing.get_args(annotation)
    return annotation in (int, float) or (bool(args) and any(_numeric(a) for a in args))


def _model_of(annotation: object) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        model = _model_of(arg)
        if model is not None:
            return model
    return None


def _numeric_fields(model: type[BaseModel], prefix: str) -> list[str]:
    out = []
    for name, field in model.model_fields.items():
        path = f"{prefix}{name}"
        annotation = field.annotation
        if typing.get_origin(annotation) is list:
            path += "[]"
        elif typing.get_origin(annotation) is dict:
            path += ".*"
        sub = _model_of(annotation)
        if sub is not None and sub.__module__.startswith("study.protocol"):
            if sub.__name__ != "AssistantVariant":  # its own module bounds its overrides
                out += _numeric_fields(sub, f"{path}.")
        elif _numeric(annotation) and not (
            isinstance(annotation, type) and issubclass(annotation, bool)
        ):
            out.append(path)
    return out


def test_every_numeric_protocol_field_has_a_row_with_a_unit_and_a_reason() -> None:
    fields = _numeric_fields(Protocol, "")
    fields += [f"scene.{key}" for key in ("approach_height", "clearance", "path_separation")]
    fields += [f"scene.*.{axis}" for axis in ("x", "y", "yaw")]
    fields += ["scene.table_x[]", "scene.table_y[]", "scene.view.target[]"]
    fields += [f"scene.view.{key}" for key in ("distance", "yaw", "pitch")]
    assert "participants.simulated.sigma" in fields and "phases[].trials_per_task" in fields
    missing = [f for f in fields if bound_of(f) is None]
    assert not missing, f"numeric fields without a row in study/protocol/bounds.py: {missing}"
    for key, row in BOUNDS.items():
        assert row.why, key
        assert row.low <= row.usual[0] <= row.usual[1] <= row.high, key


def test_every_row_names_a_parameter_that_exists(smoke: Protocol) -> None:
    from study.cli import build_parser

    paths = {template(loc) for loc, _ in numbers(smoke.model_dump(mode="python"))}
    # fields at their defaults may be left out of the dump (the variation settings are)
    paths |= {f"participants.simulated.{name}" for name in SimulatedSpec.model_fields}
    scene_keys = {f"scene.{f}" for f in SceneConfig.__dataclass_fields__}
    help_text = " ".join(
        option
        for action in build_parser()._subparsers._group_actions  # type: ignore[union-attr]
        for sub in action.choices.values()  # type: ignore[union-attr]
        for a in sub._actions
        for option in a.option_strings
    )
    for key in BOUNDS:
        if key.startswith("-"):
            assert key in help_text.split(), key
        elif key.startswith("scene."):
            head = key.split(".")[1].removesuffix("[]")
            assert f"scene.{head}" in scene_keys or key.startswith("scene.*"), key
        elif not key.startswith("survey.responder"):
            assert (
                key in paths
                or bound_of(key) is not None
                and any(bound_of(p) is BOUNDS[key] for p in paths)
            ), key


@settings(max_examples=100, deadline=None)
@given(
    low=st.floats(-1e6, 1e6),
    width=st.floats(0, 1e6),
    value=st.floats(-3e6, 3e6),
    low_open=st.booleans(),
    high_open=st.booleans(),
)
def test_a_bound_refuses_exactly_the_values_outside_its_interval(
    low: float, width: float, value: float, low_open: bool, high_open: bool
) -> None:
    high = low + width
    row = Bound("m", low, high, (low, high), "test", low_open=low_open, high_open=high_open)
    inside = (low < value or (not low_open and value == low)) and (
        value < high or (not high_open and value == high)
    )
    assert (row.refusal(value) is None) == inside
    assert row.refusal(math.inf) is not None and row.refusal(math.nan) is not None


def _leaves(protocol: Protocol) -> list[tuple[str, str, str]]:
    """(override path, row key, path in messages) of every number of the protocol."""
    out = []
    for loc, _ in numbers(protocol.model_dump(mode="python")):
        dotted = ".".join(str(part) for part in loc)
        out.append((dotted, template(loc), format_path(loc)))
    return out


def test_every_number_of_a_protocol_refuses_infinity_and_its_row_the_implausible(
    smoke: Protocol,
) -> None:
    leaves = _leaves(smoke)
    assert len(leaves) > 40
    for dotted, key, shown in leaves:
        for bad in (math.inf, -math.inf, math.nan):
            with pytest.raises(ProtocolError) as err:
                with_overrides(smoke, **{dotted: bad})
            assert "\n" not in str(err.value)
        if dotted.startswith("analysis."):
            continue  # the plan's ranges are the analysis plan's own (analysis.plan)
        row = bound_of(key)
        assert row is not None, key
        beyond = row.high + max(1.0, abs(row.high))
        if isinstance(smoke_value(smoke, dotted), int):
            beyond = int(beyond)
        with pytest.raises(ProtocolError) as err:
            with_overrides(smoke, **{dotted: beyond})
        assert err.value.path == shown, str(err.value)
        assert row.unit in str(err.value), (dotted, str(err.value))


def smoke_value(protocol: Protocol, dotted: str) -> object:
    node: typing.Any = protocol.model_dump(mode="python")
    for part in dotted.split("."):
        node = node[int(part)] if isinstance(node, list) else node[part]
    return node


def test_shipped_protocols_validate_without_warnings() -> None:
    for path in sorted((ROOT / "protocols").glob("*.yaml")):
        assert unusual(load_protocol(path)) == [], path.name


def test_an_unusual_value_is_warned_on_with_its_usual_range(smoke: Protocol) -> None:
    odd = with_overrides(smoke, **{"participants.simulated.delay": 2.0})
    (warning,) = unusual(odd)
    assert warning.startswith("participants.simulated.delay: 2 s is unusual (usual: 0 to 1 s")
    slow = with_overrides(smoke, **{"interface.max_speed": 0.01})
    assert any("cruises at 0.01 m/s" in w for w in unusual(slow))


def test_the_docs_page_holds_the_current_table() -> None:
    page = (ROOT / "docs" / "validation.md").read_text()
    assert markdown_table() in page, "run `sari validate --bounds` and paste it into the page"


def test_objects_are_the_scene_rows_objects() -> None:
    # scene.*.x and friends stand for every object: none of them has a row of its own
    assert not any(f"scene.{name}." in key for key in BOUNDS for name in OBJECTS)


def test_strict_models_refuse_non_finite_numbers() -> None:
    class Probe(StrictModel):
        value: float

    with pytest.raises(ValueError, match="finite"):
        Probe(value=math.inf)
