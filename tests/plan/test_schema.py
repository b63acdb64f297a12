"""Plan schema: parsing, world/local frames, goal snapping and precise format errors."""

import json
import math

import pytest

from parkmind.errors import PlanFormatError
from parkmind.plan import (
    GOAL_HEADING_TOL,
    GOAL_POSITION_TOL,
    MAX_SEGMENTS,
    ManeuverPlan,
    anchor_problems,
    load_plan,
    parse_plan,
    plan_json_schema,
    plan_to_dict,
)
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset

SEDAN = vehicle_preset("sedan")


def make_scene(offset=(0.0, 0.0)):
    ox, oy = offset
    ws = [[ox, oy], [ox + 30, oy], [ox + 30, oy + 12], [ox, oy + 12]]
    obstacle = [[ox + 12, oy + 7], [ox + 16, oy + 7], [ox + 16, oy + 12], [ox + 12, oy + 12]]
    return Scene.build(name="t", workspace=ws, obstacles=[obstacle], start=[ox + 3, oy + 3, 0.0],
                       goal=[ox + 24, oy + 3, math.pi], vehicle=SEDAN)


def seg(anchor, mode="forward", rationale="why"):
    return {"anchor": list(anchor), "mode": mode, "rationale": rationale}


def good_plan(offset=(0.0, 0.0)):
    ox, oy = offset
    return {"segments": [seg([ox + 10, oy + 3, 0.0], "forward", "stage"),
                         seg([ox + 24, oy + 3, math.pi], "reverse", "park")]}


def test_parse_valid_plan():
    scene = make_scene()
    plan = parse_plan(good_plan(), scene)
    assert isinstance(plan, ManeuverPlan)
    assert len(plan) == 2
    assert plan.segments[0].anchor == Pose(10, 3, 0.0)
    assert [s.mode for s in plan.segments] == ["forward", "reverse"]
    assert plan.segments[0].rationale == "stage"
    assert plan.segments[1].direction == -1


def test_world_frame_round_trip_far_from_origin():
    off = (512_000.0, 4_300_000.0)
    scene = make_scene(off)
    assert scene.origin != (0.0, 0.0)
    plan = parse_plan(good_plan(off), scene)
    assert plan.segments[0].anchor.x == pytest.approx(10.0)  # local frame
    d = plan_to_dict(plan, scene)
    assert d["segments"][0]["anchor"] == pytest.approx([off[0] + 10, off[1] + 3, 0.0])
    assert parse_plan(d, scene) == plan


def test_last_anchor_snapped_to_goal_within_tolerance():
    scene = make_scene()
    data = good_plan()
    data["segments"][-1]["anchor"] = [24 + 0.6 * GOAL_POSITION_TOL, 3.0, math.pi - 0.5 * GOAL_HEADING_TOL + 2 * math.pi]
    plan = parse_plan(data, scene)
    assert plan.segments[-1].anchor == scene.goal


def test_last_anchor_not_goal_is_an_error():
    scene = make_scene()
    data = good_plan()
    data["segments"][-1]["anchor"] = [24.0 + 2 * GOAL_POSITION_TOL, 3.0, math.pi]
    with pytest.raises(PlanFormatError, match=r"segments\[1\]\.anchor: the last anchor must be the goal"):
        parse_plan(data, scene)
    data["segments"][-1]["anchor"] = [24.0, 3.0, math.pi + 2 * GOAL_HEADING_TOL]
    with pytest.raises(PlanFormatError, match=r"segments\[1\]\.anchor.*2\.0 deg away"):
        parse_plan(data, scene)


@pytest.mark.parametrize(
    "mutate, pattern",
    [
        (lambda d: d.update(segments=[]), r"segments: must contain at least one segment"),
        (lambda d: d.update(segments=d["segments"] * 7), r"has 14 segments; at most MAX_SEGMENTS_EXTENDED = 12"),
        (lambda d: d["segments"][0].update(mode="backward"), r"segments\[0\]\.mode: must be 'forward' or 'reverse', got 'backward'"),
        (lambda d: d["segments"][1].update(anchor=[24, 3]), r"segments\[1\]\.anchor: must be \[x, y, theta\]"),
        (lambda d: d["segments"][0].update(anchor=[10, float("nan"), 0]), r"segments\[0\]\.anchor\[1\]: must be a finite number"),
        (lambda d: d["segments"][0].update(anchor=[10, 3, float("inf")]), r"segments\[0\]\.anchor\[2\]: must be a finite number"),
        (lambda d: d["segments"][0].update(anchor=[10, "3", 0]), r"segments\[0\]\.anchor\[1\]: must be a number, got '3'"),
        (lambda d: d["segments"][0].update(anchor=[10, True, 0]), r"segments\[0\]\.anchor\[1\]: must be a number"),
        (lambda d: d["segments"][0].update(anchor="10,3,0"), r"segments\[0\]\.anchor: must be \[x, y, theta\]"),
        (lambda d: d["segments"][0].pop("mode"), r"segments\[0\]\.mode: is required"),
        (lambda d: d["segments"][0].update(anchr=[1, 2, 3]), r"segments\[0\]\.anchr: unknown field"),
        (lambda d: d["segments"][0].update(rationale=3), r"segments\[0\]\.rationale: must be a string"),
        (lambda d: d.update(extra=1), r"extra: unknown field \(allowed: segments\)"),
        (lambda d: d.update(segments={"a": 1}), r"segments: must be a list of segment objects"),
        (lambda d: d["segments"].__setitem__(0, [10, 3, 0]), r"segments\[0\]: must be an object"),
        (lambda d: d["segments"][0].update(anchor=[-5.0, 3.0, 0.0]),
         r"segments\[0\]\.anchor: position \(-5\.000, 3\.000\) lies outside the workspace"),
    ],
)
def test_format_errors_name_segment_and_field(mutate, pattern):
    data = good_plan()
    mutate(data)
    with pytest.raises(PlanFormatError, match=pattern):
        parse_plan(data, make_scene(), source="plan.json")


def test_error_message_has_source_and_lists_several_problems():
    data = good_plan()
    data["segments"][0]["mode"] = "sideways"
    data["segments"][1]["anchor"] = [1, 2]
    with pytest.raises(PlanFormatError) as info:
        parse_plan(data, make_scene(), source="plan.json")
    msg = str(info.value)
    assert msg.startswith("plan.json: ")
    assert "segments[0].mode" in msg and "segments[1].anchor" in msg


def test_not_an_object_and_bad_json():
    with pytest.raises(PlanFormatError, match=r"plan must be a JSON object"):
        parse_plan([1, 2, 3], make_scene())
    with pytest.raises(PlanFormatError, match=r"not valid JSON .* line 1"):
        parse_plan('{"segments": [', make_scene())


def test_parse_json_text_like_an_llm_reply():
    plan = parse_plan(json.dumps(good_plan()), make_scene())
    assert len(plan) == 2


def test_colliding_anchor_is_not_a_format_error_but_a_problem():
    scene = make_scene()
    data = good_plan()
    data["segments"][0]["anchor"] = [14.0, 8.0, 0.0]  # inside the obstacle
    plan = parse_plan(data, scene)
    problems = anchor_problems(plan, scene)
    assert len(problems) == 1
    assert problems[0].startswith("segments[0] anchor (14.000, 8.000, 0.000)") and "obstacles[0]" in problems[0]
    assert anchor_problems(parse_plan(good_plan(), scene), scene) == []


def test_anchor_problems_flags_a_segment_that_does_not_move():
    scene = make_scene()
    data = {"segments": [seg([3, 3, 0.0]), seg([24, 3, math.pi], "reverse")]}
    problems = anchor_problems(parse_plan(data, scene), scene)
    assert any("equals the start pose" in p for p in problems)


def test_load_plan(tmp_path):
    scene = make_scene()
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(good_plan()))
    assert load_plan(path, scene) == parse_plan(good_plan(), scene)
    with pytest.raises(PlanFormatError, match=r"cannot read plan file"):
        load_plan(tmp_path / "missing.json", scene)
    path.write_text(json.dumps({"segments": [seg([24, 3, math.pi], "fly")]}))
    with pytest.raises(PlanFormatError, match=rf"{path}: segments\[0\]\.mode"):
        load_plan(path, scene)


def test_rationale_optional_and_schema_exported():
    scene = make_scene()
    plan = parse_plan({"segments": [{"anchor": [24, 3, math.pi], "mode": "reverse"}]}, scene)
    assert plan.segments[0].rationale == ""
    schema = plan_json_schema()
    assert "segments" in schema["properties"]


def test_llm_replies_keep_the_shorter_cap_plan_files_the_extended_one():
    from parkmind.plan.schema import MAX_SEGMENTS_EXTENDED

    data = good_plan()
    data["segments"] = data["segments"] * 5  # 10 segments
    assert MAX_SEGMENTS < 10 <= MAX_SEGMENTS_EXTENDED
    assert len(parse_plan(data, make_scene())) == 10
    with pytest.raises(PlanFormatError, match=rf"has 10 segments; at most MAX_SEGMENTS = {MAX_SEGMENTS}"):
        parse_plan(data, make_scene(), max_segments=MAX_SEGMENTS)
