"""OpenAIDecider through the real ``openai`` client against a scripted server on 127.0.0.1."""

from __future__ import annotations

import base64
import json

import pytest

from parkmind.decision.base import DecisionContext, FailureEvidence, Feedback
from parkmind.decision.evidence import describe_evidence
from parkmind.decision.llm import PLACEHOLDER_API_KEY, OpenAIDecider
from parkmind.decision.online import OnlineOptions, run_online
from parkmind.errors import ConfigError
from parkmind.knowledge.base import KnowledgeBase, KnowledgeEntry
from parkmind.knowledge.predicates import Predicate
from parkmind.plan.schema import parse_plan

CTX = DecisionContext(attempt=0, max_attempts=3)


def test_good_plan(server, make_decider, scene, sx):
    server.push(sx.plan(sx.GOOD))
    decider = make_decider()
    proposal = decider.propose(scene, CTX)
    assert proposal.error is None
    assert proposal.plan == parse_plan({"segments": sx.GOOD}, scene)
    (call,) = proposal.calls
    assert (call.role, call.model, call.parse_status, call.retries) == ("decision", sx.MODEL, "ok", 0)
    assert call.usage == {"prompt_tokens": 1200, "completion_tokens": 80, "total_tokens": 1280}
    assert call.latency > 0 and len(call.request_hash) == 64
    (req,) = server.requests
    assert req["path"] == "/v1/chat/completions"
    body = req["json"]
    assert body["model"] == sx.MODEL and body["temperature"] == 0.0
    assert body["response_format"]["type"] == "json_schema"
    assert body["response_format"]["json_schema"]["schema"]["properties"]["segments"]["maxItems"] == 8
    assert [m["role"] for m in body["messages"]] == ["system", "user"]


def test_prompt_carries_task_geometry_vehicle_and_knowledge(server, make_decider, scene, sx):
    server.push(sx.plan(sx.GOOD))
    entry = KnowledgeEntry("kb-1", "lanes with a kerb block", (Predicate("heading_change", high=10.0),),
                           allowed=("stay in the upper half",), forbidden=("cutting the corner of obstacle 0",))
    retrieved = KnowledgeBase((entry,)).retrieve(scene)
    assert [r.id for r in retrieved] == ["kb-1"]
    make_decider().propose(scene, DecisionContext(attempt=0, max_attempts=3, knowledge=retrieved))
    text = server.user_text()
    for needle in ('"llm-test"', "drive along a lane past a kerb block", "attempt 1 of 3",
                   "obstacles[0]: [[12.000, 0.000], [16.000, 0.000], [16.000, 3.000], [12.000, 3.000]]",
                   "[[0.000, 0.000], [30.000, 0.000], [30.000, 12.000], [0.000, 12.000]]",
                   "Start pose: [3.000, 6.000, 0.0000]", "Goal pose: [22.000, 6.000, 0.0000]",
                   "4.500 m long and 1.850 m wide", "wheelbase 2.700 m", "0.900 m behind",
                   "Minimum turning radius of the reference point: 5.000 m", "0.4951 rad",
                   "Clearance radius rho = 1.00 m", "workspace boundary 2.10 m",
                   "[kb-1] Applies to: lanes with a kerb block", "Matched: heading_change <= 10 deg (scene: 0 deg)",
                   "Allowed: stay in the upper half",
                   "Forbidden: cutting the corner of obstacle 0", "No image is attached"):
        assert needle in text, needle


def test_world_frame_in_and_out(server, make_decider, far_scene, sx):
    ox, oy = far_scene.origin
    assert (ox, oy) == (500000.0, 200000.0)
    segs = [{"anchor": [500022.0, 200006.0, 0.0], "mode": "forward", "rationale": "straight"}]
    server.push(sx.plan(segs))
    proposal = make_decider().propose(far_scene, CTX)
    text = server.user_text()
    assert "Start pose: [500003.000, 200006.000, 0.0000]" in text and "[500012.000, 200000.000]" in text
    assert proposal.plan is not None
    assert proposal.plan.segments[0].anchor == far_scene.goal  # local frame, snapped to the goal
    assert far_scene.goal.x == pytest.approx(22.0)


def test_bad_plan_then_good_through_the_online_loop(server, make_decider, scene, sx):
    """The loop counts the bad reply as an attempt; the second prompt carries its feedback."""
    bad = [{"anchor": [12.0, 7.0, 0.0], "mode": "forward", "rationale": "stop short"}]  # last anchor != goal
    server.push(sx.plan(bad), sx.plan(sx.GOOD))
    result = run_online(scene, make_decider(), OnlineOptions(max_attempts=3))
    assert result.success and len(result.attempts) == 2
    first = result.attempts[0]
    assert first.proposal.plan is None and "the last anchor must be the goal" in first.proposal.error
    assert first.feedback is not None and first.feedback.calls == ()  # proposal failures need no feedback LLM
    second_prompt = server.user_text(1)
    assert "## Previous attempts (all failed)" in second_prompt
    assert first.feedback.text in second_prompt
    assert "the last anchor must be the goal (22.000, 6.000, 0.0000)" in second_prompt
    assert "Previous attempts (all failed)" not in server.user_text(0)
    d = result.to_dict(scene)
    assert [c["parse_status"] for c in d["attempts"][0]["llm_calls"]] == ["schema_error"]
    assert d["decider"]["name"] == "openai" and d["decider"]["api_key_source"] == "argument"


def test_feedback_disabled_hides_history(server, make_decider, scene, sx):
    fb = Feedback(text="FEEDBACK-MARKER: move the anchor up", evidence=FailureEvidence(0, "proposal", "x"))
    history = (({"segments": sx.GOOD}, fb),)
    server.push(sx.plan(sx.GOOD), sx.plan(sx.GOOD))
    decider = make_decider()
    decider.propose(scene, DecisionContext(attempt=1, max_attempts=3, history=history, feedback_enabled=False))
    decider.propose(scene, DecisionContext(attempt=1, max_attempts=3, history=history, feedback_enabled=True))
    assert "FEEDBACK-MARKER" not in server.user_text(0) and "attempt 2 of 3" in server.user_text(0)
    assert "FEEDBACK-MARKER" in server.user_text(1) and '"rationale": "pass the kerb block"' in server.user_text(1)


GOAL = {"anchor": [22.0, 6.0, 0.0], "mode": "forward", "rationale": "goal"}
MALFORMED = [
    # (reply content or kwargs, expected status, expected fragment of the error)
    ("Sure! I would drive forward and then stop at the goal.", "malformed_json", "contains no JSON object"),
    ('{"segments": [{"anchor": [12, 7, 0], "mode": "forward"', "malformed_json", "never closed"),
    ('```json\n{"segments": [{"anchor": [22, 6, 0], "mode": "forward",]}\n```', "malformed_json", "not valid JSON"),
    (json.dumps({"segments": [{"anchor": [22.0, 6.0, 0.0]}]}), "schema_error", "segments[0].mode: is required"),
    (json.dumps({"segments": [{"mode": "forward"}]}), "schema_error", "segments[0].anchor: is required"),
    (json.dumps({"segments": [{**GOAL, "speed": 2}]}), "schema_error", "segments[0].speed: unknown field"),
    (json.dumps({"segments": [{**GOAL, "mode": "back"}]}), "schema_error", "must be 'forward' or 'reverse'"),
    (json.dumps({"plan": [GOAL]}), "schema_error", "segments: is required"),
    (json.dumps([GOAL]), "schema_error", "plan must be a JSON object"),
    (json.dumps({"segments": [{"anchor": [12.0, 7.0, 0.0], "mode": "forward"}]}), "schema_error",
     "the last anchor must be the goal"),
    (json.dumps({"segments": [{"anchor": [40.0, 7.0, 0.0], "mode": "forward"}, GOAL]}), "schema_error",
     "segments[0].anchor: position (40.000, 7.000) lies outside the workspace W"),
    # NaN is not JSON: the strict reader (parkmind.jsonio) rejects it before the schema sees it
    ('{"segments": [{"anchor": [12.0, NaN, 0.0], "mode": "forward"}, ' + json.dumps(GOAL) + "]}", "malformed_json",
     "NaN is not a JSON number"),
    ('{"segments": [{"anchor": [12.0, "7", 0.0], "mode": "forward"}, ' + json.dumps(GOAL) + "]}", "schema_error",
     "segments[0].anchor[1]: must be a number"),
    (json.dumps({"segments": []}), "schema_error", "must contain at least one segment"),
    (json.dumps({"segments": [GOAL] * 9}), "schema_error", "has 9 segments; at most MAX_SEGMENTS = 8"),
    (json.dumps({"segments": [{"anchor": [12.0, 7.0, 90.0], "mode": "forward"}, GOAL]}), "units_error",
     "segments[0].anchor: heading 90 is larger than 2*pi in magnitude; headings must be radians (90 deg would be 1.5708 rad)"),
    (json.dumps({"segments": [{"anchor": [1200.0, 700.0, 0.0], "mode": "forward"}, {**GOAL, "anchor": [2200, 600, 0]}]}),
     "units_error", "wrong units or frame"),
    (json.dumps({"segments": [{"anchor": [14.0, 2.0, 0.0], "mode": "forward"}, GOAL]}), "collision",
     "segments[0] anchor (14.000, 2.000, 0.0000): the footprint penetrates obstacles[0] by"),
    (json.dumps({"segments": [{"anchor": [6.0, 0.5, 0.0], "mode": "forward"}, GOAL]}), "collision",
     "the footprint penetrates the workspace boundary by"),
    ("I'm sorry, but I can't help with planning vehicle maneuvers.", "refusal", "reads as a refusal"),
    ({"content": None, "refusal": "I cannot assist with that."}, "refusal", "reply: the model refused to answer"),
    ({"content": "", "finish_reason": "stop"}, "empty", "reply: empty"),
    ({"content": None}, "empty", "reply: empty"),
    ({"content": "   \n  "}, "empty", "reply: empty"),
    ({"content": '{"segments": [{"anchor": [12.0, 7.0', "finish_reason": "length"}, "truncated", "finish_reason=length"),
    ({"content": "", "finish_reason": "content_filter"}, "refusal", "content filter"),
]


@pytest.mark.parametrize("reply,status,fragment", MALFORMED, ids=[f"{k}-{m[1]}" for k, m in enumerate(MALFORMED)])
def test_malformed_reply_is_a_failed_proposal(server, make_decider, scene, sx, reply, status, fragment):
    kwargs = reply if isinstance(reply, dict) else {"content": reply}
    server.push(sx.completion(**kwargs))
    proposal = make_decider().propose(scene, CTX)
    assert proposal.plan is None
    assert fragment in proposal.error, proposal.error
    (call,) = proposal.calls
    assert call.parse_status == status and call.error == proposal.error and call.retries == 0
    assert len(server.requests) == 1  # a bad reply is an attempt, never retried as a server fault


def test_shallow_anchor_overlap_goes_through_to_the_ocp(server, make_decider, scene, sx):
    # footprint bottom edge at y = 3.0 - 0.03 overlaps the obstacle top (y = 3) by 3 cm: the OCP may absorb it
    y = 3.0 - 0.03 + scene.vehicle.half_width
    server.push(sx.plan([{"anchor": [14.0, y, 0.0], "mode": "forward"}, GOAL]))
    proposal = make_decider().propose(scene, CTX)
    assert proposal.plan is not None and proposal.calls[0].parse_status == "ok"
    assert any("penetrates obstacles[0] by 0.030 m" in n for n in proposal.notes), proposal.notes


def test_reply_in_a_fence_after_thinking(server, make_decider, scene, sx):
    text = ("<think>maybe {\"segments\": []} ... no</think>Here is the plan:\n```json\n"
            + json.dumps({"segments": sx.GOOD}) + "\n```\nGood luck {not json}")
    server.push(sx.completion(text))
    assert make_decider().propose(scene, CTX).plan == parse_plan({"segments": sx.GOOD}, scene)


def test_image_attached_when_enabled(server, make_decider, scene, sx):
    server.push(sx.plan(sx.GOOD))
    proposal = make_decider(image=True, image_size_px=256).propose(scene, CTX)
    content = server.requests[0]["json"]["messages"][1]["content"]
    assert isinstance(content, list) and [p["type"] for p in content] == ["text", "image_url"]
    url = content[1]["image_url"]["url"]
    assert url.startswith("data:image/png;base64,")
    png = base64.b64decode(url.split(",", 1)[1])
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 1000
    assert "The attached image shows the scene" in content[0]["text"]
    recorded = proposal.calls[0].messages[1]["content"][1]["image_url"]["url"]  # elided in the record
    assert recorded.startswith("elided:image/png;sha256=") and f"bytes={len(png)}" in recorded


def test_image_absent_when_disabled(server, make_decider, scene, sx):
    server.push(sx.plan(sx.GOOD))
    make_decider(image=False).propose(scene, CTX)
    raw = json.dumps(server.requests[0]["json"])
    assert isinstance(server.requests[0]["json"]["messages"][1]["content"], str)
    assert "image_url" not in raw and "data:image" not in raw


def test_response_format_auto_falls_back_and_remembers(server, make_decider, scene, sx):
    server.push(sx.error(400, "response_format 'json_schema' is not supported by this model", param="response_format"),
                sx.plan(sx.GOOD), sx.plan(sx.GOOD))
    decider = make_decider()
    first = decider.propose(scene, CTX)
    assert first.plan is not None
    assert [c.parse_status for c in first.calls] == ["unsupported_response_format", "ok"]
    assert first.calls[0].request_hash != first.calls[1].request_hash
    assert "response_format" in server.requests[0]["json"] and "response_format" not in server.requests[1]["json"]
    assert server.requests[0]["json"]["messages"] == server.requests[1]["json"]["messages"]
    second = decider.propose(scene, CTX)
    assert second.plan is not None and len(second.calls) == 1
    assert "response_format" not in server.requests[2]["json"]
    assert decider.describe()["response_format_active"] == "none"


def test_response_format_none_and_json_schema_modes(server, make_decider, scene, sx):
    server.push(sx.plan(sx.GOOD), sx.error(400, "response_format json_schema unsupported"))
    assert make_decider(response_format="none").propose(scene, CTX).plan is not None
    assert "response_format" not in server.requests[0]["json"]
    strict = make_decider(response_format="json_schema").propose(scene, CTX)  # no fallback: a clear failure
    assert strict.plan is None and strict.error.startswith("server: HTTP 400") and len(server.requests) == 2


def test_temperature_none_is_not_sent(server, make_decider, scene, sx):
    server.push(sx.plan(sx.GOOD))
    make_decider(temperature=None).propose(scene, CTX)
    assert "temperature" not in server.requests[0]["json"]


def test_no_api_key_anywhere(server, make_decider, scene, sx, tmp_path, monkeypatch):
    """The key from the environment reaches the server's Authorization header and nothing else."""
    monkeypatch.setenv("OPENAI_API_KEY", sx.FAKE_KEY)
    path = tmp_path / "run.jsonl"
    server.push(sx.plan(sx.GOOD), sx.completion("the anchor was too low"), sx.error(401, f"bad key {sx.FAKE_KEY}"))
    decider = make_decider(api_key=None, transcript=path, image=True, image_size_px=256)
    proposal = decider.propose(scene, CTX)
    fb = decider.feedback(scene, FailureEvidence(0, "solve", "segment 0 failed", plan={"segments": sx.GOOD},
                                                 failed_segment=0, rationales={0: "pass"}), CTX)
    failed = decider.propose(scene, CTX)
    assert server.requests[0]["headers"]["authorization"] == f"Bearer {sx.FAKE_KEY}"
    assert failed.plan is None and "authentication failed" in failed.error and "OPENAI_API_KEY" in failed.error
    assert len(server.requests) == 3  # 401 is not retried
    texts = [path.read_text(encoding="utf-8"), repr(decider), json.dumps(decider.describe()), failed.error,
             json.dumps([c.to_dict() for c in proposal.calls + fb.calls + failed.calls]), str(vars(decider))]
    for text in texts:
        assert sx.FAKE_KEY not in text
        assert "PARKMIND-fake-key" not in text
    assert decider.describe()["api_key_source"] == "OPENAI_API_KEY"


def test_api_key_sources(server, make_decider, scene, sx, monkeypatch):
    monkeypatch.setenv("PARKMIND_API_KEY", "sk-from-parkmind-env")
    monkeypatch.setenv("OPENAI_API_KEY", "sk-from-openai-env")
    server.push(sx.plan(sx.GOOD), sx.plan(sx.GOOD), sx.plan(sx.GOOD))
    make_decider(api_key=None).propose(scene, CTX)
    monkeypatch.delenv("PARKMIND_API_KEY")
    make_decider(api_key=None).propose(scene, CTX)
    monkeypatch.delenv("OPENAI_API_KEY")
    d = make_decider(api_key=None)
    d.propose(scene, CTX)
    auth = [r["headers"]["authorization"] for r in server.requests]
    assert auth == ["Bearer sk-from-parkmind-env", "Bearer sk-from-openai-env", f"Bearer {PLACEHOLDER_API_KEY}"]
    assert d.describe()["api_key_source"] == "placeholder"


def test_constructor_checks(server):
    with pytest.raises(ConfigError, match="base_url"):
        OpenAIDecider("localhost:11434", "m")
    with pytest.raises(ConfigError, match="response_format"):
        OpenAIDecider(server.url, "m", response_format="json")
    with pytest.raises(ConfigError, match="timeout"):
        OpenAIDecider(server.url, "m", timeout=0)
    with pytest.raises(ConfigError, match="model"):
        OpenAIDecider(server.url, "")
    with pytest.raises(ConfigError, match="unexpected keyword"):
        OpenAIDecider(server.url, "m", colour="red")
    with pytest.raises(ConfigError, match="unknown prompt template"):
        OpenAIDecider(server.url, "m", decision_template="decision.v99")


# -- feedback LLM --------------------------------------------------------------------------------------------
SOLVE_EVIDENCE = FailureEvidence(
    attempt=0, stage="solve", message="segment 0 (reverse): collision",
    plan={"segments": [{"anchor": [22.0, 6.0, 0.0], "mode": "reverse", "rationale": "back into the goal"}]},
    failed_segment=0, segment_status="collision",
    worst={"kind": "obstacle", "amount": 0.112, "unit": "m", "step": 67, "time": 17.5, "pose": [19.28, 4.51, 3.33],
           "obstacle": 0, "edge": None, "clearance": -0.063, "detail": "footprint overlaps obstacles[0]"},
    terminal_reached=True, terminal_position_error=0.0, terminal_heading_error=0.0,
    rationales={0: "back into the goal"},
)


def test_feedback_llm_diagnosis_reaches_the_next_prompt(server, make_decider, scene, sx):
    diagnosis = "DIAG: reversing 19 m cannot move the car forward; drive forward instead."
    server.push(sx.completion(diagnosis), sx.plan(sx.GOOD))
    decider = make_decider()
    fb = decider.feedback(scene, SOLVE_EVIDENCE, CTX)
    (call,) = fb.calls
    assert call.role == "feedback" and call.parse_status == "ok" and call.response == diagnosis
    assert fb.text.startswith(diagnosis) and describe_evidence(SOLVE_EVIDENCE) in fb.text
    body = server.requests[0]["json"]
    assert "response_format" not in body
    fb_prompt = body["messages"][1]["content"]
    for needle in ("back into the goal", "Stage: solve", '"segment_status": "collision"', "obstacles[0]:",
                   '"mode": "reverse"', "Most violated constraint"):
        assert needle in fb_prompt, needle
    assert "at most 150 words" in body["messages"][0]["content"]
    history = ((SOLVE_EVIDENCE.plan, fb),)
    decider.propose(scene, DecisionContext(attempt=1, max_attempts=3, history=history))
    assert diagnosis in server.user_text(1)


def test_feedback_falls_back_to_the_evidence_when_the_call_fails(server, make_decider, scene, sx):
    server.push(sx.error(500, "down"), sx.error(500, "down"), sx.error(500, "down"), sx.completion("  "))
    decider = make_decider()
    fb = decider.feedback(scene, SOLVE_EVIDENCE, CTX)
    assert fb.text == describe_evidence(SOLVE_EVIDENCE)
    (call,) = fb.calls
    assert call.parse_status == "server_error" and call.retries == 2 and "HTTP 500: down" in call.error
    empty = decider.feedback(scene, SOLVE_EVIDENCE, CTX)
    assert empty.text == describe_evidence(SOLVE_EVIDENCE) and empty.calls[0].parse_status == "empty"


def test_proposal_stage_feedback_needs_no_call(server, make_decider, scene):
    ev = FailureEvidence(attempt=1, stage="proposal", message="reply: segments[0].mode: is required")
    fb = make_decider().feedback(scene, ev, CTX)
    assert fb.calls == () and fb.text == describe_evidence(ev) and server.requests == []
    assert "segments[0].mode: is required" in fb.text


def test_headings_in_radians_with_degrees_only_for_orientation(server, make_decider, scene, sx):
    server.push(sx.plan(sx.GOOD))
    make_decider().propose(scene, CTX)
    system = server.requests[0]["json"]["messages"][0]["content"]
    assert "radians" in system and "Never use degrees" in system
    assert "(heading 0 deg)" in server.user_text()
