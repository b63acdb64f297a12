"""PlanRequest (the options of `parkmind plan`, also the web API's) and plan_scene."""

from __future__ import annotations

import math

import pytest

from parkmind.errors import ConfigError
from parkmind.planning.request import PlanRequest, plan_scene
from parkmind.scene.builtin import builtin_scene


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"planner": "rrt"}, "unknown planner 'rrt'"),
    ({"budget": 0}, "budget must be a finite number of seconds > 0"),
    ({"budget": math.inf}, "budget must be a finite number"),
    ({"budget": True}, "budget must be a finite number"),
    ({"attempts": 0}, "attempts must be an integer >= 1"),
    ({"attempts": 2.0}, "attempts must be an integer >= 1"),
    ({"simulate": 1}, "simulate must be true or false"),
    ({"model": 3}, "model must be a string"),
    ({"knowledge": " "}, "knowledge must name a knowledge base"),
])
def test_bad_requests_are_config_errors(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        PlanRequest(**kwargs)


def test_from_mapping_checks_keys_and_types_and_keeps_defaults():
    assert PlanRequest.from_mapping(None) == PlanRequest()
    assert PlanRequest.from_mapping({"budget": 5, "base_url": None}) == PlanRequest(budget=5)
    with pytest.raises(ConfigError, match=r"unknown plan option\(s\) \['speed'\]; allowed: planner, budget"):
        PlanRequest.from_mapping({"speed": 1})
    with pytest.raises(ConfigError, match="planner must be a string"):
        PlanRequest.from_mapping({"planner": ["a"]})
    with pytest.raises(ConfigError, match="must be a JSON object"):
        PlanRequest.from_mapping([1])
    assert PlanRequest(record="t.jsonl").to_dict()["record"] == "t.jsonl"


def test_a_baseline_with_the_closed_loop():
    scene = builtin_scene("garage-01")
    events = []
    outcome = plan_scene(scene, PlanRequest(planner="hybrid-astar", simulate=True), progress=events.append)
    assert outcome.planned and outcome.success and outcome.baseline is not None and outcome.online is None
    assert outcome.data["planner"] == "hybrid-astar" and outcome.data["simulation"]["status"] == "reached"
    assert outcome.simulation.success and outcome.trajectory is outcome.baseline.trajectory
    assert events == []  # baselines report no progress of their own


def test_the_method_reports_progress_and_a_failed_closed_loop_is_not_a_success():
    scene = builtin_scene("bay-reverse-01")
    events = []
    outcome = plan_scene(scene, PlanRequest(attempts=1, budget=60), progress=events.append)
    assert outcome.online is not None and outcome.data["attempts"] and outcome.data["planner"] == "se-llm-ocp"
    assert events[0]["event"] == "attempt_started" and events[-1]["event"] == "attempt_finished"
    assert "simulation" not in outcome.data and outcome.success == outcome.planned
    # the exit-code rule of `parkmind plan --simulate`: both must succeed
    failed_loop = type("Sim", (), {"success": False})()
    from dataclasses import replace

    assert not replace(outcome, request=PlanRequest(simulate=True), simulation=failed_loop).success
    assert not replace(outcome, request=PlanRequest(simulate=True), simulation=None).success
