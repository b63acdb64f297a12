"""JSON extraction from free-form replies and the checks beyond the plan schema (no server)."""

from __future__ import annotations

import json

from parkmind.decision.llm import check_reply, extract_json
from parkmind.decision.llm.reply import collision_problems, units_problems
from parkmind.plan.schema import parse_plan

PLAN = {"segments": [{"anchor": [22.0, 6.0, 0.0], "mode": "forward", "rationale": "a {brace} and a \"quote\""}]}


def test_whole_reply_fence_and_first_balanced_object():
    text = json.dumps(PLAN)
    assert extract_json(text) == (PLAN, None)
    assert extract_json(f"Plan:\n```json\n{text}\n```\nDone.") == (PLAN, None)
    assert extract_json(f"Plan:\n```\n{text}\n```") == (PLAN, None)
    assert extract_json(f"Here you go: {text} -- and {{note}} after") == (PLAN, None)
    assert extract_json(f'First {{"a": 1}} then {text}') == (PLAN, None)  # the object with "segments" wins
    assert extract_json(f'<think>{{"segments": []}}</think>{text}') == (PLAN, None)
    assert extract_json('<think>unclosed {"segments": [] ...') == (None, "the reply contains no JSON object")


def test_extraction_failures_say_why():
    assert "never closed" in extract_json('text {"segments": [{"anchor": [1, 2')[1]
    assert "code block is not valid JSON" in extract_json('```json\n{"segments": [,]}\n```')[1]
    assert "not valid JSON" in extract_json("see {segments: 1}")[1]
    assert extract_json("no braces here")[1] == "the reply contains no JSON object"


def test_check_reply_ok_and_snapped(scene):
    near_goal = {"segments": [{"anchor": [22.02, 6.01, 0.005], "mode": "forward"}]}
    check = check_reply(json.dumps(near_goal), scene)
    assert check.ok and check.plan.segments[-1].anchor == scene.goal


def test_units_problems_only_for_implausible_values(scene):
    ok = {"segments": [{"anchor": [12.0, 7.0, -6.2], "mode": "forward"}, {"anchor": [22, 6, 0], "mode": "forward"}]}
    assert units_problems(ok, scene) == []
    deg = {"segments": [{"anchor": [12.0, 7.0, -180.0], "mode": "forward"}]}
    assert "heading -180 is larger than 2*pi" in units_problems(deg, scene)[0]
    near = {"segments": [{"anchor": [35.0, 7.0, 0.0], "mode": "forward"}]}  # outside W but not absurd
    assert units_problems(near, scene) == []
    assert units_problems({"segments": "x"}, scene) == [] and units_problems([], scene) == []


def test_collision_problems_give_depth_and_escape(scene):
    plan = parse_plan({"segments": [{"anchor": [14.0, 2.5, 0.0], "mode": "forward"},
                                    {"anchor": [22.0, 6.0, 0.0], "mode": "forward"}]}, scene)
    rejected, notes = collision_problems(plan, scene, max_penetration=0.05)
    assert len(rejected) == 1 and notes == []
    # the footprint reaches y = 2.5 - 0.925 = 1.575 into the obstacle top at y = 3: depth 1.425 m, escape +y
    assert "penetrates obstacles[0] by 1.425 m; moving the anchor by (+0.000, +1.425) m" in rejected[0]
    rejected, notes = collision_problems(plan, scene, max_penetration=2.0)
    assert rejected == [] and len(notes) == 1
