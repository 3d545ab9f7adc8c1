"""The registry of assistant kinds and the nested learner configs built from overrides."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from support import numerics
from support.assist_data import dataset, replayed

from assist.authors import AuthorsAssistant, AuthorsDropout
from assist.base import Assistant
from assist.dagger import DAgger, DaggerConfig
from assist.recipe_config import RECIPE_KEYS, Recipe, flat, nested
from assist.sari import SariAssistant, SariConfig
from study.experiments.learner_settings import authors_config
from study.experiments.scripted import replayed_confidences
from study.protocol import ProtocolError, parse_protocol
from study.protocol.assistants import AssistantVariant, learner_config
from study.protocol.errors import Problem
from study.protocol.kinds import ASSISTANT_KINDS, Goals, kind_of
from study.run.learners import new_learner

ROOT = Path(__file__).resolve().parents[1]
MAIN = ROOT / "tests" / "data" / "main_checkpoints"
"""Checkpoints written by the code before the recipe was nested (``make.py`` there)."""

PAIRS = [(kind, recipe) for kind, row in ASSISTANT_KINDS.items() for recipe in row.recipes]


def _as_overrides(config: Any) -> dict[str, Any]:
    """A config as the nested mapping a protocol would write (tuples as lists)."""

    def plain(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        return list(value) if isinstance(value, tuple) else value

    return plain(dataclasses.asdict(config))


@pytest.mark.parametrize(("kind", "recipe"), PAIRS)
def test_every_kinds_config_round_trips_through_the_override_builder(
    kind: str, recipe: str
) -> None:
    default = learner_config(kind, recipe=recipe)
    cls = kind_of(kind).recipe(recipe).config_class()
    if cls is None:
        assert default is None
        return
    assert isinstance(default, cls)
    # every field given (nested), or the recipe's fields flat: the same config again
    assert learner_config(kind, _as_overrides(default), recipe=recipe) == default
    assert learner_config(kind, flat(default), recipe=recipe) == default
    # each number changed (where the config accepts the new value) survives it too
    rng = np.random.default_rng(len(kind) + len(recipe))
    changed_any = False
    for key, value in flat(default).items():
        if isinstance(value, bool) or not isinstance(value, float):
            continue
        new = value * float(rng.uniform(0.5, 0.99)) if value else float(rng.uniform(0.01, 0.1))
        try:
            changed = learner_config(kind, {key: new}, recipe=recipe)
        except Problem:
            continue
        assert learner_config(kind, _as_overrides(changed), recipe=recipe) == changed, key
        assert flat(changed)[key] == new != value, key
        changed_any = True
    assert changed_any


def test_the_flat_recipe_keys_land_in_the_nested_recipe_in_each_layer() -> None:
    config = learner_config("sari", {"state_noise": 0.0}, {"recipe": {"lr": 1e-3}})
    assert config.recipe.state_noise == 0.0 and config.recipe.lr == 1e-3
    # the latent terms stay the learned assistant's, not the bare recipe's zeros
    assert config.recipe.kl_weight == SariConfig().recipe.kl_weight > 0
    # a later flat layer wins over an earlier nested one, as any later layer does
    assert learner_config("dagger", {"recipe": {"lr": 1e-3}}, {"lr": 2e-3}).recipe.lr == 2e-3
    assert nested(SariConfig, {"lr": 1.0, "latent": 2}) == {"latent": 2, "recipe": {"lr": 1.0}}
    assert nested(AuthorsDropout, {"lr": 1.0}) == {"lr": 1.0}  # no recipe: left alone
    assert set(RECIPE_KEYS) == {f.name for f in dataclasses.fields(Recipe)}


@pytest.mark.parametrize(
    ("layer", "path", "reason"),
    [
        ({"recipe": {"lrr": 1.0}}, ("recipe", "lrr"), "unknown field"),
        ({"lrr": 1.0}, ("lrr",), "unknown field"),
        ({"arbitration": {"gainn": 1.0}}, ("arbitration", "gainn"), "unknown field"),
        ({"lr": 1e-3, "recipe": {"lr": 2e-3}}, ("recipe", "lr"), "both flat"),
        ({"recipe": {"lr": -1.0}}, ("recipe", "lr"), "out of range"),
        ({"lr": -1.0}, ("recipe", "lr"), "out of range"),
        ({"recipe": {"trainer": "fast"}}, ("recipe",), "unknown trainer"),
        ({"recipe": 3}, ("recipe",), "expected a mapping"),
    ],
)
def test_a_bad_override_names_its_key_path(
    layer: dict[str, Any], path: tuple[str, ...], reason: str
) -> None:
    with pytest.raises(Problem) as err:
        learner_config("sari", layer)
    assert err.value.path == path and reason in err.value.reason


def test_a_protocol_error_names_the_nested_key_path() -> None:
    data = {
        "study": "t",
        "version": "1",
        "participants": {"simulated": {"count": 1}},
        "assistants": {"v": {"kind": "dagger", "config": {"recipe": {"lrr": 1.0}}}},
        "phases": [{"name": "p", "tasks": ["notepad"], "conditions": ["v"], "trials_per_task": 1}],
    }
    with pytest.raises(ProtocolError, match=r"assistants\.v\.config\.recipe\.lrr"):
        parse_protocol(data, "x.yaml")
    data["assistants"]["v"]["config"] = {"kl_weight": 0.1}  # DAgger has no latent
    with pytest.raises(ProtocolError, match="act on a latent"):
        parse_protocol(data, "x.yaml")


class _Kinematics:
    """Enough of the arm's kinematics for the goal assistants to be built."""

    def position(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(q)[:3]


BUILT = {
    ("sari", "sari"): SariAssistant,
    ("sari", "authors"): AuthorsAssistant,
    ("dagger", "sari"): DAgger,
    ("dagger", "authors"): AuthorsAssistant,
    ("dropout", "sari"): "DropoutDAgger",
    ("dropout", "authors"): AuthorsDropout,
    ("bayes", "sari"): "Bayes",
    ("bayes", "authors"): "AuthorsBayes",
    ("noassist", "sari"): "NoAssist",
}


@pytest.mark.parametrize(("kind", "recipe"), PAIRS)
def test_each_kind_builds_through_the_registry(kind: str, recipe: str) -> None:
    row = kind_of(kind)
    config = learner_config(kind, recipe=recipe)
    goals = None
    if row.needs_goals:
        goals = Goals(np.array([[0.5, 0.0, 0.3], [0.4, 0.2, 0.3]]), ["a", "b"], _Kinematics(), 0.02)
    assistant = row.recipe(recipe).build(config, goals)
    want = BUILT[(kind, recipe)]
    name = want if isinstance(want, str) else want.__name__
    assert type(assistant).__name__ == name and isinstance(assistant, Assistant)
    if row.learns:  # the runner builds the same thing, with the fit's seed
        variant = AssistantVariant.model_validate({"kind": kind, "recipe": recipe})
        learner = new_learner(variant, 5, {})
        assert type(learner) is type(assistant)
        assert learner.config == dataclasses.replace(assistant.config, seed=5)  # type: ignore[attr-defined]
    else:
        assert not row.learns and kind in ("bayes", "noassist")


def test_the_protocols_authors_dropout_is_the_experiments_authors_dropout() -> None:
    # E2's row fits AuthorsDropout(authors_config(seed, quick)); the protocol path must
    # build the same model, so on the same data it gives the same confidence and beta
    data, seed = dataset(per_goal=2, seed=3), 11
    theirs = dataclasses.replace(authors_config(seed, quick=True), epochs=4)
    row = AuthorsDropout(theirs)
    variant = AssistantVariant.model_validate({"kind": "dropout", "recipe": "authors"})
    protocol = new_learner(variant, seed, {"authors": {"epochs": 4}})
    assert isinstance(protocol, AuthorsDropout) and protocol.config == row.config
    row.fit(data)
    protocol.fit(data)
    np.testing.assert_array_equal(
        replayed_confidences(row, data[0]), replayed_confidences(protocol, data[0])
    )
    betas = []
    for model in (row, protocol):
        model.reset()
        betas.append([model.act(q, a)[1] for q, a in zip(data[1].q, data[1].a_h, strict=True)])
    assert betas[0] == betas[1] and max(betas[0]) > 0.0


def test_checkpoints_written_before_the_recipe_was_nested_still_load(tmp_path: Path) -> None:
    numerics.require_pinned()
    stored = np.load(MAIN / "main_checkpoints_rollouts.npz")
    sari = SariAssistant.load(MAIN / "main_sari.pt")
    assert sari.config.recipe == Recipe(
        lr=2e-3, state_noise=0.1, kl_weight=1.65e-3, earlier_prefix=0.563, trainer="lean"
    )
    dagger = DAgger.load(MAIN / "main_dagger.pt")
    assert dagger.config.recipe == Recipe(lr=2e-3, correction_gain=1.5)
    for name, model in (("sari", sari), ("dagger", dagger)):
        acts, betas = replayed(model, dataset(per_goal=2, seed=0)[0])
        np.testing.assert_array_equal(acts, stored[f"{name}_a"])
        np.testing.assert_array_equal(betas, stored[f"{name}_b"])
        # written again, the metadata is the old file's, byte for byte
        again = model.save(tmp_path / f"{name}.pt").with_suffix(".json").read_text()
        assert again == (MAIN / f"main_{name}.json").read_text()
        assert json.loads(again)["config"]["lr"] == 2e-3  # the flat layout


def test_the_flat_layout_is_the_old_field_order() -> None:
    assert list(SariConfig().to_dict())[:10] == [
        *("latent", "hidden", "decoder_hidden", "steps", "disc_steps", "batch", "lr"),
        *("lr_final", "kl_weight", "earlier_prefix"),
    ]
    assert DaggerConfig.from_dict(DaggerConfig().to_dict()) == DaggerConfig()
    assert "kl_weight" not in DaggerConfig().to_dict()


def test_loading_the_protocol_package_and_the_registry_does_not_load_torch() -> None:
    code = (
        "import sys\n"
        "import study.protocol, study.protocol.kinds, study.protocol.assistants\n"
        "print(sorted(m for m in ('torch', 'pandas', 'scipy', 'pybullet') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    # reading a protocol needs neither the learners nor the analysis' tables and statistics
    assert out.stdout.strip() == "[]"
