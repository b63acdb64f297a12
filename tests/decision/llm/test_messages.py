"""The decision and feedback messages: world frame, every scene family, vehicle kinds."""

from __future__ import annotations

import json

import pytest

from parkmind.decision.base import DecisionContext, FailureEvidence, Feedback
from parkmind.decision.llm.messages import PromptSet, build_decision_messages, build_feedback_messages, fmt, plan_text
from parkmind.scene.builtin import INSTANCES, builtin_scene
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset

PROMPTS = PromptSet.load()
CTX = DecisionContext(attempt=0, max_attempts=3)


@pytest.mark.parametrize("name", sorted(INSTANCES))
def test_every_builtin_scene_renders(name):
    scene = builtin_scene(name)
    messages = build_decision_messages(scene, CTX, PROMPTS, image_png=None, rho_cap=1.0)
    text = messages[1]["content"]
    assert "$" not in text.replace("$$", "")
    for i in range(len(scene.obstacles)):
        assert f"obstacles[{i}]: [[" in text
    g = scene.to_world(scene.goal)
    assert f"Goal pose: [{fmt(g.x)}, {fmt(g.y)}, {fmt(g.theta, 4)}]" in text
    ev = FailureEvidence(0, "validate", "sweep collision", plan={"segments": [{"anchor": [g.x, g.y, g.theta],
                         "mode": "reverse", "rationale": "r"}]}, validation_errors=({"kind": "sweep", "segment": 0,
                         "message": "footprint overlaps obstacles[0]"},), rationales={0: "r"})
    fb = build_feedback_messages(scene, ev, "described", PROMPTS, rho_cap=1.0)
    assert '"kind": "sweep"' in fb[1]["content"] and "described" in fb[1]["content"]


def test_diffdrive_vehicle_and_shifted_image_note():
    ox = 250000.0
    scene = Scene.build(name="robot", workspace=[[ox, 0], [ox + 6, 0], [ox + 6, 4], [ox, 4]], obstacles=[],
                        start=[ox + 1, 2, 0], goal=[ox + 5, 2, 3.1], vehicle=vehicle_preset("diffdrive"))
    text = build_decision_messages(scene, CTX, PROMPTS, image_png=b"png", rho_cap=1.0)[1]["content"][0]["text"]
    assert "differential drive" in text and "turn in place" in text and "yaw rate 1.50 rad/s" in text
    assert "add (250000, 0) to coordinates read off the image" in text
    assert "  - (none)" in text


def test_history_lists_plans_and_feedback_in_order():
    plan = {"segments": [{"anchor": [12.00001, 7.0, 0.123456], "mode": "forward", "rationale": "up"}]}
    history = ((plan, Feedback("FB-ONE", FailureEvidence(0, "solve", "m"))), (None, None))
    scene = builtin_scene(sorted(INSTANCES)[0])
    text = build_decision_messages(scene, DecisionContext(2, 3, history=history), PROMPTS, image_png=None,
                                   rho_cap=1.0)[1]["content"]
    a1, a2 = text.index("### Attempt 1"), text.index("### Attempt 2")
    assert a1 < text.index("FB-ONE") < a2
    assert '"anchor": [12.0, 7.0, 0.1235]' in text
    assert "No usable plan was obtained." in text[a2:] and "(no diagnosis was recorded" in text[a2:]
    assert "attempt 3 of 3" in text


def test_plan_text_is_valid_json():
    plan = {"segments": [{"anchor": [1.23456, 2, 3.14159265], "mode": "reverse", "rationale": "ünïcode"}]}
    assert json.loads(plan_text(plan))["segments"][0] == {"anchor": [1.235, 2.0, 3.1416], "mode": "reverse",
                                                          "rationale": "ünïcode"}
    assert fmt(-0.0001) == "0.000" and fmt(-1.5, 1) == "-1.5"
