"""The decider registry: built-in names, plugin deciders by ``module:attribute`` (a class built
from its options, or a factory), through the library, ``parkmind plan`` and the bench."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from parkmind.bench.suite import resolve_suite
from parkmind.bench.tasks import DeciderSpec, RunTask, execute
from parkmind.cli.main import app
from parkmind.decision.base import DeciderOptions
from parkmind.decision.geometric import GeometricDecider
from parkmind.decision.registry import (
    DECIDERS,
    check_decider,
    decider_deterministic,
    decider_flag,
    decider_identity,
    make_decider,
)
from parkmind.errors import ConfigError
from parkmind.planning import make_planner
from parkmind.scene.builtin import builtin_scene

SCENE = "bay-reverse-01"


def test_builtin_names_build_their_classes():
    assert DECIDERS == ("geometric", "openai", "replay")
    assert isinstance(make_decider("geometric"), GeometricDecider)
    assert type(make_decider("openai", base_url="http://127.0.0.1:9/v1", model="m")).__name__ == "OpenAIDecider"
    assert not decider_deterministic("openai") and decider_deterministic("geometric")
    assert decider_flag("openai", "records_transcript") and decider_flag("replay", "replays_transcript")
    assert not decider_flag("geometric", "records_transcript")


def test_bad_names_and_options_are_config_errors():
    with pytest.raises(ConfigError, match="unknown decider 'oracle'"):
        make_decider("oracle")
    with pytest.raises(ConfigError, match="--decider openai needs --base-url"):
        check_decider("openai", DeciderOptions(model="m"))
    with pytest.raises(ConfigError, match="--decider replay needs --transcript"):
        make_decider("replay")
    with pytest.raises(ConfigError, match="cannot import"):
        make_decider("no_such_module_xyz:Thing")


def test_identity_is_the_deciders_own():
    assert decider_identity("geometric") == {"name": "geometric"}
    a = decider_identity("openai", DeciderOptions(base_url="http://a", model="m"))
    assert a == decider_identity("openai", DeciderOptions(base_url="http://b", model="m"))  # the URL does not count
    assert a == {"name": "openai", "model": "m", "image": True}


def test_plugin_class_and_factory(toy_deciders):
    toy = make_decider(f"{toy_deciders}:ToyDecider", DeciderOptions(model="blue"))
    assert toy.name == "toy" and toy.label == "blue" and toy.describe()["label"] == "blue"
    assert decider_identity(f"{toy_deciders}:ToyDecider", DeciderOptions(model="blue")) == \
        {"name": f"{toy_deciders}:ToyDecider", "label": "blue"}
    assert make_decider(f"{toy_deciders}:make_toy").label == "factory"
    assert decider_identity(f"{toy_deciders}:make_toy") == {"name": f"{toy_deciders}:make_toy"}
    with pytest.raises(ConfigError, match="not a parkmind Decider"):
        make_decider(f"{toy_deciders}:not_a_decider")
    with pytest.raises(ConfigError, match="not a parkmind Decider subclass"):
        make_decider(f"{toy_deciders}:NotADecider")


def test_geometric_for_budget_caps_the_search_only_below_its_own_cap():
    decider = GeometricDecider()
    assert decider.for_budget(10 * decider.options.time_budget) is decider
    capped = decider.for_budget(2.0)
    assert isinstance(capped, GeometricDecider) and capped.options.time_budget == 2.0
    assert make_decider("geometric").for_budget(1e9).options == decider.options


def test_plugin_decider_through_the_library(toy_deciders):
    scene = builtin_scene(SCENE)
    result = make_planner("se-llm-ocp", decider=f"{toy_deciders}:ToyDecider").plan(scene, budget=60.0)
    assert result.success and result.decider["name"] == "toy" and len(result.attempts) == 1
    refused = make_planner("se-llm-ocp", decider=f"{toy_deciders}:ToyDecider").plan(builtin_scene("angled-01"))
    assert not refused.success and "knows bay-reverse-01 only" in refused.attempts[0]["proposal_error"]


def test_plugin_decider_through_the_cli(toy_deciders, tmp_path):
    out = tmp_path / "r.json"
    res = CliRunner().invoke(app, ["plan", SCENE, "--decider", f"{toy_deciders}:ToyDecider", "--kb", "empty",
                                   "--attempts", "1", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "with decider toy" in res.output and out.exists()
    res = CliRunner().invoke(app, ["plan", SCENE, "--decider", "no_such_module_xyz:Thing"])
    assert res.exit_code == 2 and "cannot import" in res.output


def test_plugin_decider_through_the_bench(toy_deciders, tmp_path):
    entry = resolve_suite(SCENE)[0]
    spec = DeciderSpec(f"{toy_deciders}:ToyDecider", model="green")
    task = RunTask(entry.id, entry.spec, entry.hash, "se-llm-ocp", decider=spec, attempts=1)
    assert spec.deterministic and spec.identity() == {"name": spec.name, "label": "green"}
    assert task.method == f"se-llm-ocp[{spec.name}:green]"
    rec = execute(task)
    assert rec["outcome"] == "validated", rec["error"]
    assert rec["planning"]["decider"]["name"] == "toy" and rec["planning"]["decider"]["label"] == "green"
    res = CliRunner().invoke(app, ["bench", "--suite", SCENE, "--planners", "se-llm-ocp", "--decider", spec.name,
                                   "--kb", "empty", "--workers", "0", "--out", str(tmp_path / "b"), "--no-figures"])
    assert res.exit_code == 0, res.output
    assert "1 runs (0 resumed): 1 validated" in res.output
