import itertools
import json
import random
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from study.errors import StudyError, UsageError
from study.ids import PSEUDONYM
from study.people.config import SimulatedConfig
from study.people.table import STYLES
from study.protocol import (
    CONDITIONS,
    Phase,
    Protocol,
    ProtocolError,
    balanced_latin_square,
    condition_order,
    describe,
    load_protocol,
    parse_protocol,
    protocol_sha256,
    trial_schedule,
    with_overrides,
)
from study.trial.tasks import TASKS

ROOT = Path(__file__).resolve().parent.parent
PAPER, SMOKE, PAPER_REAL = (
    ROOT / "protocols" / name for name in ("paper.yaml", "smoke.yaml", "paper_real.yaml")
)
SHIPPED = sorted((ROOT / "protocols").glob("*.yaml"))
BAD = Path(__file__).resolve().parent / "support" / "protocols_bad"


def _raw(path: Path) -> dict[str, Any]:
    data = yaml.safe_load(path.read_text())
    assert isinstance(data, dict)
    return data


def _shuffled(value: Any, rnd: random.Random) -> Any:
    """The same data with every mapping's keys in a random order."""
    if isinstance(value, dict):
        keys = list(value)
        rnd.shuffle(keys)
        return {k: _shuffled(value[k], rnd) for k in keys}
    if isinstance(value, list):
        return [_shuffled(v, rnd) for v in value]
    return value


def _phase(**fields: Any) -> Phase:
    base: dict[str, Any] = {
        "name": "p",
        "tasks": ["notepad", "tape"],
        "conditions": ["noassist"],
        "trials_per_task": 3,
    }
    return Phase.model_validate(base | fields)


def _minimal(**fields: Any) -> dict[str, Any]:
    base: dict[str, Any] = {
        "study": "t",
        "version": "1",
        "participants": {"simulated": {"count": 2}},
        "phases": [
            {"name": "a", "tasks": ["notepad"], "conditions": ["noassist"], "trials_per_task": 2}
        ],
    }
    return base | fields


# ---------------------------------------------------------------------- shipped protocols
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_protocol_loads_and_describes_itself(path: Path) -> None:
    protocol = load_protocol(path)
    assert protocol.source == str(path)
    text = describe(protocol)
    for phase in protocol.phases:
        assert phase.name in text
    assert f"{protocol.trials_per_participant} per participant" in text


def test_paper_protocol_follows_the_design() -> None:
    p = load_protocol(PAPER)
    sim = p.participants.simulated
    assert sim is not None and sim.count == 10 and sim.sigma == 0.1
    assert set(sim.style_pool or []) == set(STYLES)
    assert [ph.name for ph in p.phases] == ["known_demos", "known", "learn", "revisit"]
    demos, known, learn, revisit = p.phases
    assert demos.conditions == ["noassist"] and demos.tasks == ["notepad", "tape"]
    assert known.conditions == ["bayes", "sari"] and known.requires == ["known_demos"]
    assert known.known_goals == ["notepad", "tape"] and p.counterbalanced(known)
    assert learn.tasks == ["cup", "drawer"] and learn.trials_per_task == 9
    assert learn.retrain_every == 3 and set(learn.conditions) == {"sari", "noassist"}
    assert revisit.conditions == ["noassist", "sari_task", "sari_all"]
    assert revisit.requires == ["learn"]
    assert p.survey is not None and p.survey.synthetic
    assert p.survey.scales == dict.fromkeys(
        ["recognize", "replicate", "return", "improve", "prefer"], 3
    )
    assert (p.survey.low, p.survey.high) == (1, 7)


def test_the_real_protocol_is_the_paper_study_for_people() -> None:
    real, paper = load_protocol(PAPER_REAL), load_protocol(PAPER)
    assert real.participants.real is not None and real.participants.count == 10
    study = [phase for phase in real.phases if not phase.practice]
    assert study == paper.phases  # a practice phase first, then the paper's study
    practice = [phase for phase in real.phases if phase.practice]
    assert [p.name for p in practice] == ["practice"] and real.phases[0].practice
    assert not set(practice[0].tasks) & {t for p in paper.phases for t in p.tasks}
    assert not real.display.show_beta
    assert real.survey is not None and not real.survey.synthetic


def test_a_practice_phase_cannot_be_required_nor_count_as_data() -> None:
    base = {
        "study": "x",
        "version": "1",
        "participants": {"real": {"input": "keyboard"}},
    }
    practice = {"name": "try", "kind": "practice", "tasks": ["cup"], "conditions": ["noassist"]}
    practice["trials_per_task"] = 1
    needs = {"name": "go", "tasks": ["cup"], "conditions": ["noassist"], "trials_per_task": 1}
    with pytest.raises(ProtocolError, match="practice phase"):
        parse_protocol({**base, "phases": [practice, {**needs, "requires": ["try"]}]})
    learned = {**needs, "conditions": ["sari"]}
    with pytest.raises(ProtocolError, match="needs a learned model"):
        parse_protocol({**base, "phases": [practice, learned]})
    with pytest.raises(ProtocolError, match="phase kind"):
        parse_protocol({**base, "phases": [{**practice, "kind": "warmup"}]})


def test_smoke_protocol_is_tiny_and_has_every_phase() -> None:
    smoke, paper = load_protocol(SMOKE), load_protocol(PAPER)
    assert smoke.participants.count == 2
    assert [ph.name for ph in smoke.phases] == [ph.name for ph in paper.phases]
    assert all(ph.trials_per_task <= 2 for ph in smoke.phases)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
@pytest.mark.parametrize("seed", range(5))
def test_sha256_is_stable_under_key_reordering(path: Path, seed: int) -> None:
    protocol = load_protocol(path)
    dumped = json.loads(json.dumps(protocol.model_dump(mode="json")))
    again = parse_protocol(_shuffled(dumped, random.Random(seed)))
    assert protocol_sha256(again) == protocol_sha256(protocol)
    raw = parse_protocol(_shuffled(_raw(path), random.Random(seed)))
    assert protocol_sha256(raw) == protocol_sha256(protocol)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_sha256_changes_when_a_value_changes(path: Path) -> None:
    protocol = load_protocol(path)
    sha = protocol_sha256(protocol)
    assert len(sha) == 64
    who = (
        {"participants.simulated.sigma": 0.2}
        if protocol.participants.simulated is not None
        else {"participants.real.input": "joystick"}
    )
    for change in (
        {"seed": protocol.seed + 1},
        who,
        {"phases.0.trials_per_task": 5},
        {"scene.cup.x": 0.25},
    ):
        assert protocol_sha256(with_overrides(protocol, **change)) != sha, change


def test_defaults_are_resolved_into_the_protocol() -> None:
    p = parse_protocol(_minimal())
    sim = p.participants.simulated
    assert sim is not None and sim.sigma == SimulatedConfig().sigma
    assert p.scene["cup"] == {"x": 0.24, "y": -0.5, "yaw": 0.0}
    explicit = parse_protocol(_minimal(scene={"cup": {"x": 0.24, "y": -0.5}}, seed=0))
    assert protocol_sha256(explicit) == protocol_sha256(p)


# ---------------------------------------------------------------------- bad files
TASK_NAMES = ", ".join(TASKS)
BAD_TABLE = [
    ("unknown_task.yaml", "phases[1].tasks[0]", f"unknown task 'cupp' (known: {TASK_NAMES})"),
    ("unknown_condition.yaml", "phases[0].conditions[1]", "unknown condition 'sary' (known: "),
    ("unknown_style.yaml", "participants.simulated.style", "unknown style 'zigzag' (known: "),
    ("unknown_style_for_task.yaml", "participants.simulated.styles.drawer", "style 'wobbly'"),
    ("unknown_style_in_pool.yaml", "participants.simulated.style_pool[2]", "style 'hasty'"),
    ("styles_unknown_task.yaml", "participants.simulated.styles.mug", "unknown task 'mug'"),
    (
        "zero_count.yaml",
        "participants.simulated.count",
        "0 participants is outside [1, 10000] participants",
    ),
    ("negative_trials.yaml", "phases[0].trials_per_task", "-2 trials is outside [1, 1000] trials"),
    ("trials_not_integer.yaml", "phases[0].trials_per_task", "valid integer (got 'three')"),
    ("retrain_cadence_too_large.yaml", "phases[0].retrain_every", "only 3 trials per task"),
    ("model_before_data.yaml", "phases[0].conditions[1]", "'dagger' needs a learned model"),
    ("model_task_scope_without_task_data.yaml", "phases[1].conditions[0]", "'cup' trial"),
    ("requires_unknown_phase.yaml", "phases[1].requires[0]", "unknown phase 'lern' (phases: "),
    ("requires_later_phase.yaml", "phases[0].requires[0]", "must come earlier"),
    ("duplicate_phase_name.yaml", "phases[1].name", "duplicate phase name 'known'"),
    ("duplicate_condition.yaml", "phases[0].conditions[1]", "'noassist' is listed twice"),
    ("bayes_without_known_goals.yaml", "phases[0].known_goals", "required when 'bayes'"),
    ("known_goals_with_skill.yaml", "phases[0].known_goals[1]", "'drawer' is a skill"),
    ("both_simulated_and_real.yaml", "participants", "exactly one of 'simulated' or 'real'"),
    ("neither_simulated_nor_real.yaml", "participants", "(got neither)"),
    ("real_unknown_input.yaml", "participants.real.input", "(known: joystick, keyboard)"),
    ("real_id_not_pseudonym.yaml", "participants.real.ids[1]", "'Alice' is not a pseudonym"),
    ("survey_low_not_below_high.yaml", "survey.high", "greater than low (7), got 7"),
    ("survey_zero_items.yaml", "survey.scales.prefer", "0 items is outside [1, 50] items"),
    ("synthetic_survey_with_real.yaml", "survey.synthetic", "needs simulated participants"),
    ("unknown_top_level_key.yaml", "top level", "unknown key 'phasess' (known: study, "),
    ("unknown_phase_key.yaml", "phases[0]", "unknown key 'trails_per_task' (known: name, "),
    ("missing_phases.yaml", "phases", "missing required key"),
    ("yaml_syntax_error.yaml", "line 6, column 7", "invalid YAML"),
    ("duplicate_yaml_key.yaml", "line 11, column 5", "duplicate key 'trials_per_task'"),
    ("not_a_mapping.yaml", "top level", "expected a mapping of protocol keys"),
    ("empty.yaml", "top level", "the protocol is empty"),
    ("bad_scene_key.yaml", "scene", "unknown scene keys ['cupp'] (known: "),
    ("bad_scene_value.yaml", "scene.cup.y", "expected a number, got 'left'"),
    ("unknown_order.yaml", "phases[0].order", "(known: blocked, alternating, random)"),
    ("unknown_data_scope.yaml", "phases[0].data_scope", "(known: all, task, phase)"),
    ("sigma_negative.yaml", "participants.simulated.sigma", "outside [0, 2] full deflection"),
    ("probe_max_below_probe_after.yaml", "participants.simulated.probe_max", ">= probe_after"),
    ("interface_zero_speed.yaml", "interface.max_speed", "0 m/s is outside [0.005, 2] m/s"),
    ("version_not_string.yaml", "version", "expected a string (quote it in YAML) (got 1.0)"),
    ("no_such_file.yaml", "", "no such file"),
]


@pytest.mark.parametrize(("name", "path", "reason"), BAD_TABLE, ids=[row[0] for row in BAD_TABLE])
def test_bad_protocol_is_refused_naming_file_path_and_reason(
    name: str, path: str, reason: str
) -> None:
    file = BAD / name
    with pytest.raises(ProtocolError) as info:
        load_protocol(file)
    message = str(info.value)
    assert message.startswith(f"{file}: {path}: " if path else f"{file}: "), message
    assert reason in message, message
    assert "\n" not in message and "pydantic" not in message.lower()
    assert "Value error" not in message and "[key]" not in message
    assert info.value.source == str(file) and info.value.path == path


def test_every_bad_file_is_in_the_table() -> None:
    files = {p.name for p in BAD.glob("*.yaml")}
    listed = {row[0] for row in BAD_TABLE}
    assert files == listed - {"no_such_file.yaml"}
    assert len(files) >= 15


def test_protocol_error_is_a_study_error_and_counts_further_errors() -> None:
    data = _minimal(version=2, participants={"simulated": {"count": 0}})
    with pytest.raises(StudyError, match=r"^x\.yaml: version: .* \(and 1 more\)$"):
        parse_protocol(data, "x.yaml")


def test_parse_refuses_a_list_item_that_is_not_a_mapping() -> None:
    with pytest.raises(ProtocolError, match=r"^<dict>: phases\[0\]: expected a mapping"):
        parse_protocol(_minimal(phases=[3]))


def test_a_condition_listed_first_gives_data_only_without_counterbalancing() -> None:
    phase = {
        "name": "a",
        "tasks": ["notepad"],
        "conditions": ["noassist", "sari"],
        "trials_per_task": 2,
    }
    parse_protocol(_minimal(phases=[phase], counterbalance=False))
    with pytest.raises(ProtocolError, match=r"phases\[0\]\.conditions\[1\]: 'sari' needs"):
        parse_protocol(_minimal(phases=[phase]))
    parse_protocol(_minimal(phases=[phase | {"counterbalance": False}]))
    parse_protocol(_minimal(phases=[phase | {"retrain_every": 1}]))
    with pytest.raises(ProtocolError, match=r"conditions\[0\]: 'sari' needs"):
        parse_protocol(_minimal(phases=[phase | {"conditions": ["sari", "noassist"]}]))
    bayes_first = phase | {"conditions": ["bayes", "sari"], "known_goals": ["notepad"]}
    parse_protocol(_minimal(phases=[bayes_first], counterbalance=False))


def test_data_scope_phase_ignores_earlier_phases() -> None:
    first = {"name": "a", "tasks": ["cup"], "conditions": ["noassist"], "trials_per_task": 2}
    second = {"name": "b", "tasks": ["cup"], "conditions": ["dropout"], "trials_per_task": 2}
    parse_protocol(_minimal(phases=[first, second]))
    with pytest.raises(ProtocolError, match=r"phases\[1\]\.conditions\[0\].*scope \(phase\)"):
        parse_protocol(_minimal(phases=[first, second | {"data_scope": "phase"}]))


def test_simulated_spec_builds_the_participant_config() -> None:
    spec = parse_protocol(
        _minimal(participants={"simulated": {"count": 3, "sigma": 0.2, "styles": {"cup": "arc"}}})
    ).participants.simulated
    assert spec is not None
    config = spec.config()
    assert isinstance(config, SimulatedConfig)
    assert config.sigma == 0.2 and config.style_for("cup") == "arc"
    assert config.style_for("tape") == "direct"


def test_style_pool_draws_each_participants_style_from_its_seed() -> None:
    p = parse_protocol(
        _minimal(participants={"simulated": {"count": 3, "style_pool": list(STYLES)}})
    )
    spec = p.participants.simulated
    assert spec is not None
    drawn = [spec.config(seed).style for seed in range(40)]
    assert set(drawn) == set(STYLES)
    assert drawn == [spec.config(seed).style for seed in range(40)]
    with pytest.raises(UsageError, match="seed"):
        spec.config()


def test_simulated_config_errors_become_protocol_errors_with_the_key_path() -> None:
    spec = parse_protocol(_minimal()).participants.simulated
    assert spec is not None
    broken = spec.model_construct(**(spec.model_dump() | {"trust_max": 1.5}))
    with pytest.raises(ProtocolError, match=r"^participants\.simulated: .*trust_max"):
        broken.config()


def test_participant_ids_are_pseudonyms() -> None:
    assert parse_protocol(_minimal()).participants.ids() == ["S01", "S02"]
    real = parse_protocol(_minimal(participants={"real": {"input": "joystick", "ids": ["P07"]}}))
    assert real.participants.ids() == ["P07"] and real.participants.count == 1


@pytest.mark.parametrize("pid", ["P07\n", "p07", "P7", "ABCD07", "P07123", "S-01"])
def test_a_listed_id_must_be_a_whole_pseudonym(pid: str) -> None:
    real = {"real": {"input": "joystick", "ids": [pid]}}
    with pytest.raises(ProtocolError, match=r"participants\.real\.ids\[0\]: .* is not a pseudonym"):
        parse_protocol(_minimal(participants=real))


@given(st.from_regex(PSEUDONYM, fullmatch=True))
def test_every_pseudonym_is_accepted_by_the_protocol(pid: str) -> None:
    real = {"real": {"input": "joystick", "ids": [pid]}}
    assert parse_protocol(_minimal(participants=real)).participants.ids() == [pid]


# ---------------------------------------------------------------------- overrides
def test_with_overrides_changes_values_and_keeps_the_rest() -> None:
    p = load_protocol(PAPER)
    q = with_overrides(
        p,
        seed=3,
        **{"participants.simulated.count": 2, "phases.learn.trials_per_task": 6},
    )
    assert q.seed == 3 and q.participants.count == 2
    assert q.phase("learn").trials_per_task == 6
    assert q.phase("known") == p.phase("known")
    assert p.seed == 0 and p.participants.count == 10  # the original is untouched
    same = with_overrides(p)
    assert same.model_dump() == p.model_dump()
    assert protocol_sha256(same) == protocol_sha256(p)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"phases.learn.retrain_every": 10}, r"\(with overrides\): phases\[2\]\.retrain_every"),
        ({"participants.simulated.count": 0}, r"participants\.simulated\.count: 0 participants is"),
        ({"phases.0.tasks": ["cupp"]}, r"phases\[0\]\.tasks\[0\]: unknown task 'cupp'"),
        ({"seed": -1}, r"seed: -1 is outside \[0, "),
        ({"survey.low": 9}, r"survey\.high: must be greater than low \(9\)"),
        ({"phases.nope.order": "random"}, r"override 'phases\.nope\.order': no item 'nope'"),
        ({"participants.real.input": "joystick"}, r"override .*not set"),
        ({"bogus": 1}, r"top level: unknown key 'bogus'"),
    ],
)
def test_with_overrides_validates_again(change: dict[str, Any], match: str) -> None:
    with pytest.raises(ProtocolError, match=match):
        with_overrides(load_protocol(PAPER), **change)


def test_protocol_is_frozen() -> None:
    p = load_protocol(SMOKE)
    with pytest.raises(ValueError, match="frozen"):
        setattr(p, "seed", 4)  # noqa: B010 - assignment must fail at run time
    assert isinstance(p, Protocol)


# ---------------------------------------------------------------------- Latin squares
def _neighbour_pairs(rows: list[list[int]]) -> Counter[tuple[int, int]]:
    return Counter((a, b) for row in rows for a, b in itertools.pairwise(row))


@pytest.mark.parametrize("n", range(2, 7))
def test_balanced_latin_square_is_balanced(n: int) -> None:
    rows = balanced_latin_square(n)
    assert len(rows) == (n if n % 2 == 0 else 2 * n)
    for row in rows:
        assert sorted(row) == list(range(n))
    for position in range(n):
        counts = Counter(row[position] for row in rows)
        assert set(counts) == set(range(n))
        assert len(set(counts.values())) == 1
    pairs = _neighbour_pairs(rows)
    everyone = {(a, b) for a in range(n) for b in range(n) if a != b}
    assert set(pairs) == everyone
    assert set(pairs.values()) == ({1} if n % 2 == 0 else {2})


def test_balanced_latin_square_edge_cases() -> None:
    assert balanced_latin_square(1) == [[0]]
    with pytest.raises(UsageError):
        balanced_latin_square(0)


def test_condition_order_cycles_through_the_rows() -> None:
    phase = _phase(conditions=["noassist", "sari_task", "sari_all"])
    rows = balanced_latin_square(3)
    for i in range(15):
        expected = [phase.conditions[k] for k in rows[i % len(rows)]]
        assert condition_order(phase, i, counterbalance=True) == expected
    orders = {tuple(condition_order(phase, i, True)) for i in range(6)}
    assert len(orders) == 6
    assert condition_order(phase, 4, counterbalance=False) == phase.conditions
    pair = _phase(conditions=["bayes", "sari"], known_goals=["notepad"])
    assert [condition_order(pair, i, True) for i in range(3)] == [
        ["bayes", "sari"],
        ["sari", "bayes"],
        ["bayes", "sari"],
    ]
    with pytest.raises(UsageError):
        condition_order(phase, -1, True)


@given(st.integers(1, len(CONDITIONS)), st.integers(0, 1000))
def test_condition_order_is_always_a_permutation(n: int, index: int) -> None:
    conditions = list(CONDITIONS)[:n]
    phase = _phase(conditions=conditions, known_goals=["cup"], retrain_every=1)
    assert sorted(condition_order(phase, index, True)) == sorted(conditions)


# ---------------------------------------------------------------------- trial schedules
def test_blocked_schedule_runs_each_task_in_a_block() -> None:
    phase = _phase(conditions=["noassist", "dagger"], trials_per_task=2, retrain_every=1)
    got = trial_schedule(phase, ["dagger", "noassist"], np.random.default_rng(0))
    assert got == [
        ("dagger", "notepad", 0),
        ("dagger", "notepad", 1),
        ("dagger", "tape", 0),
        ("dagger", "tape", 1),
        ("noassist", "notepad", 0),
        ("noassist", "notepad", 1),
        ("noassist", "tape", 0),
        ("noassist", "tape", 1),
    ]


def test_alternating_schedule_interleaves_tasks() -> None:
    phase = _phase(tasks=["cup", "drawer", "glass"], trials_per_task=2, order="alternating")
    got = trial_schedule(phase, ["noassist"], np.random.default_rng(0))
    assert [task for _, task, _ in got] == ["cup", "drawer", "glass"] * 2
    assert [rep for _, _, rep in got] == [0, 0, 0, 1, 1, 1]


def test_random_schedule_is_seeded() -> None:
    phase = _phase(conditions=["noassist", "sari"], trials_per_task=6, order="random")
    order = ["noassist", "sari"]

    def run(seed: int) -> list[tuple[str, str, int]]:
        return trial_schedule(phase, order, np.random.default_rng(seed))

    assert run(1) == run(1)
    assert len({tuple(run(seed)) for seed in range(5)}) == 5
    first = run(1)
    assert [c for c, _, _ in first] == ["noassist"] * 12 + ["sari"] * 12
    for block in (first[:12], first[12:]):
        assert Counter(task for _, task, _ in block) == {"notepad": 6, "tape": 6}
        for task in phase.tasks:  # repetitions count up in the order they are run
            assert [rep for _, t, rep in block if t == task] == list(range(6))
    blocked = [task for task in phase.tasks for _ in range(6)]
    assert [t for _, t, _ in first[:12]] != blocked


@pytest.mark.parametrize("order", ["blocked", "alternating", "random"])
@given(tasks=st.integers(1, 4), trials=st.integers(1, 5), seed=st.integers(0, 2**32 - 1))
def test_schedule_has_every_trial_once(order: str, tasks: int, trials: int, seed: int) -> None:
    names = list(TASKS)[:tasks]
    phase = _phase(
        tasks=names, conditions=["noassist", "sari_all"], trials_per_task=trials, order=order
    )
    got = trial_schedule(phase, ["sari_all", "noassist"], np.random.default_rng(seed))
    assert len(got) == phase.trials == 2 * tasks * trials
    assert Counter(got) == {
        (c, t, r): 1 for c in phase.conditions for t in names for r in range(trials)
    }


def test_schedule_refuses_an_order_that_is_not_the_phases_conditions() -> None:
    phase = _phase(conditions=["noassist", "sari"])
    with pytest.raises(UsageError, match="not an order"):
        trial_schedule(phase, ["noassist"], np.random.default_rng(0))
    with pytest.raises(UsageError):
        trial_schedule(phase, ["noassist", "bayes"], np.random.default_rng(0))


# ------------------------------------------------- the analysis plan (issue 13)


def _paper_data() -> dict[str, Any]:
    return yaml.safe_load(PAPER.read_text())


def test_the_shipped_protocols_register_a_plan_and_paper_writes_out_the_default() -> None:
    from dataclasses import replace

    from analysis.plan import AnalysisPlan, default_plan, plan_sha256

    secondary = ["H1_authors_effort", "H2_authors_effort", "H3_authors_effort"]
    for path in (PAPER, SMOKE, PAPER_REAL):
        plan = load_protocol(path).plan
        names = [h.name for h in plan.hypotheses]
        assert [n for n in names if n not in secondary] == ["H1", "H2", "H3", "Likert"]
        assert all(h.alpha == 0.025 and h.sidedness == "one-sided" for h in plan.hypotheses)
    # paper.yaml: the default plan, and the authors' effort as secondary dvs of H1-H3
    paper = load_protocol(PAPER).plan
    primary = AnalysisPlan(tuple(h for h in paper.hypotheses if h.name not in secondary))
    assert plan_sha256(primary) == plan_sha256(default_plan())
    for name in secondary:
        h = paper.hypothesis(name)
        twin = replace(default_plan().hypothesis(name.split("_")[0]), name=name, dv=h.dv)
        assert h.dv in ("authors_effort", "authors_command_effort")
        reasons = replace(
            h.decision,
            margin=twin.decision.margin,
            magnitude=twin.magnitude,
        )
        assert replace(h, decision=reasons, min_complete_reason=twin.min_complete_reason) == twin
        # only the reasons' texts differ ("as H1")
    assert plan_sha256(load_protocol(PAPER_REAL).plan) == plan_sha256(default_plan())


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        (("H1", "margin", "value"), 1.5, r"analysis\.hypotheses\.H1\.margin\.value: a share"),
        (("H1", "test"), "anova", r"H1\.test: unknown test 'anova' \(known: t, wilcoxon\)"),
        (("H2", "alpha"), 0.7, r"H2\.alpha: alpha must lie in \(0, 0\.5\)"),
        (("H3", "conditions", "new"), "dagger", r"H3\.conditions\.new: condition 'dagger'"),
        (("H1", "phase"), "nope", r"H1\.phase: unknown phase 'nope'"),
        (("H2", "margin", "kind"), "share", r"H2\.margin\.kind: a learning hypothesis"),
        (("H1", "margin", "reason"), " ", r"H1\.margin\.reason: the reason must not be empty"),
        (("H1", "min_complete", "n"), 2, r"H1\.min_complete\.n: must be at least 3"),
        (("H1", "bogus"), 1, r"analysis\.hypotheses\.H1: unknown key 'bogus'"),
    ],
)
def test_a_bad_plan_is_refused_naming_its_key_path(
    path: tuple[str, ...], value: object, match: str
) -> None:
    data = _paper_data()
    node = data["analysis"]["hypotheses"]
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ProtocolError, match=match):
        parse_protocol(data, "x.yaml")


def test_a_protocol_without_a_plan_hashes_as_before_and_gets_the_default() -> None:
    import hashlib

    from analysis.plan import default_plan

    data = _paper_data()
    del data["analysis"]
    protocol = parse_protocol(data)
    dumped = protocol.model_dump(mode="json")
    assert dumped.pop("analysis") is None
    text = json.dumps(dumped, sort_keys=True, separators=(",", ":"))
    assert protocol_sha256(protocol) == hashlib.sha256(text.encode()).hexdigest()
    assert protocol.plan == default_plan()
    assert protocol_sha256(load_protocol(PAPER)) != protocol_sha256(protocol)


def test_the_stored_plan_is_written_out_in_full_and_reads_back_the_same() -> None:
    protocol = load_protocol(SMOKE)
    again = parse_protocol(protocol.model_dump(mode="json"))
    assert again.plan == protocol.plan
    assert protocol_sha256(again) == protocol_sha256(protocol)
    h2 = protocol.model_dump(mode="json")["analysis"]["hypotheses"]["H2"]
    assert h2["rounds"] == {"size": 1, "count": 2} and h2["trend"] == "slopes"
