"""ReplayDecider reproduces a recorded run without a server: same requests, hashes, plans, calls."""

from __future__ import annotations

import json

import pytest

from parkmind.decision.base import DecisionContext, FailureEvidence
from parkmind.decision.llm import ReplayDecider, TranscriptError, record_request_hash
from parkmind.decision.online import OnlineOptions, run_online

CTX = DecisionContext(attempt=0, max_attempts=3)
SOLVE_EVIDENCE = FailureEvidence(
    attempt=0, stage="solve", message="segment 1 (forward): collision",
    plan={"segments": [{"anchor": [12.0, 7.0, 0.0], "mode": "forward", "rationale": "pass the kerb block"},
                       {"anchor": [22.0, 6.0, 0.0], "mode": "forward", "rationale": "settle on the goal"}]},
    failed_segment=1, segment_status="collision", rationales={1: "settle on the goal"},
)


def _without_timing(value):
    """The result JSON without wall-clock fields (``timing``, ``*_time``) and the decider name."""
    if isinstance(value, dict):
        return {k: _without_timing(v) for k, v in value.items()
                if k not in ("timing", "decider") and not k.endswith("_time")}
    if isinstance(value, list):
        return [_without_timing(v) for v in value]
    return value


def test_replay_reproduces_an_online_run(server, make_decider, scene, sx, tmp_path):
    path = tmp_path / "run.jsonl"
    bad = [{"anchor": [14.0, 2.0, 0.0], "mode": "forward"}, {"anchor": [22.0, 6.0, 0.0], "mode": "forward"}]
    server.push(sx.error(400, "response_format json_schema not supported"), sx.completion("no idea"),
                sx.error(503, "overloaded"), sx.plan(bad), sx.plan(sx.GOOD))
    live = run_online(scene, make_decider(transcript=path, image=True, image_size_px=256), OnlineOptions(max_attempts=3))
    assert live.success and len(live.attempts) == 3
    assert [a.proposal.calls[-1].parse_status for a in live.attempts] == ["malformed_json", "collision", "ok"]

    replayed = run_online(scene, ReplayDecider(path), OnlineOptions(max_attempts=3))
    assert len(server.requests) == 5  # the replay sent nothing
    live_d, replay_d = live.to_dict(scene), replayed.to_dict(scene)
    assert json.dumps(_without_timing(replay_d), sort_keys=True) == json.dumps(_without_timing(live_d), sort_keys=True)
    assert live_d["attempts"][0]["llm_calls"] == replay_d["attempts"][0]["llm_calls"]  # latencies too
    for a, b in zip(live.attempts, replayed.attempts):
        assert a.proposal.plan == b.proposal.plan and a.proposal.error == b.proposal.error
        assert [c.to_dict() for c in a.proposal.calls] == [c.to_dict() for c in b.proposal.calls]
        assert a.proposal.notes == b.proposal.notes
    hashes = [c.request_hash for a in live.attempts for c in a.proposal.calls]
    assert hashes == [c.request_hash for a in replayed.attempts for c in a.proposal.calls]
    assert len(set(hashes)) == 4  # fallback pair (same messages, two formats), then one request per attempt


def test_replay_reproduces_feedback_and_server_failures(server, make_decider, scene, sx, tmp_path):
    path = tmp_path / "run.jsonl"
    server.push(sx.completion("DIAG: the second anchor is too close to obstacle 0"),
                *[sx.error(500, "down")] * 3)
    live = make_decider(transcript=path)
    fb = live.feedback(scene, SOLVE_EVIDENCE, CTX)
    down = live.propose(scene, CTX)
    assert down.error == "server: HTTP 500: down; gave up after 3 tries"

    replay = ReplayDecider(path)
    fb2 = replay.feedback(scene, SOLVE_EVIDENCE, CTX)
    down2 = replay.propose(scene, CTX)
    assert fb2.text == fb.text and [c.to_dict() for c in fb2.calls] == [c.to_dict() for c in fb.calls]
    assert down2.error == down.error and [c.to_dict() for c in down2.calls] == [c.to_dict() for c in down.calls]


def test_unknown_request_hash_is_a_failed_proposal(server, make_decider, scene, far_scene, sx, tmp_path):
    path = tmp_path / "run.jsonl"
    server.push(sx.plan(sx.GOOD))
    make_decider(transcript=path).propose(scene, CTX)
    replay = ReplayDecider(path)
    other = replay.propose(scene, DecisionContext(attempt=1, max_attempts=3))  # another attempt number
    assert other.plan is None
    h = other.calls[0].request_hash
    assert other.error.startswith(f"replay: no recorded reply for request {h} in {path}")
    assert "no recorded request has this text" in other.error and other.calls[0].parse_status == "replay_miss"
    assert replay.propose(far_scene, CTX).error.startswith("replay: no recorded reply")
    assert replay.propose(scene, CTX).plan is not None  # the recorded request still replays


def test_replay_names_an_image_only_difference(server, make_decider, scene, sx, tmp_path):
    path = tmp_path / "run.jsonl"
    server.push(sx.plan(sx.GOOD))
    make_decider(transcript=path, image=True, image_size_px=256).propose(scene, CTX)
    replay = ReplayDecider(path, image_size_px=300)  # the same prompt text, another picture
    miss = replay.propose(scene, CTX)
    assert "has the same text but another scene image" in miss.error


def test_repeated_requests_replay_in_order(server, make_decider, scene, sx, tmp_path):
    path = tmp_path / "run.jsonl"
    first = [{"anchor": [22.0, 6.0, 0.0], "mode": "forward", "rationale": "one"}]
    server.push(sx.plan(first), sx.plan(sx.GOOD))
    live = make_decider(transcript=path)
    plans = [live.propose(scene, CTX).plan for _ in range(2)]
    replay = ReplayDecider(path)
    again = [replay.propose(scene, CTX).plan for _ in range(3)]
    assert again == plans + [plans[-1]]


def test_transcript_hashes_can_be_recomputed(server, make_decider, scene, sx, tmp_path):
    path = tmp_path / "run.jsonl"
    server.push(sx.plan(sx.GOOD), sx.completion("diagnosis"))
    d = make_decider(transcript=path, image=True, image_size_px=256)
    d.propose(scene, CTX)
    d.feedback(scene, SOLVE_EVIDENCE, CTX)
    lines = [json.loads(s) for s in path.read_text(encoding="utf-8").splitlines()]
    assert [r["type"] for r in lines] == ["session", "call", "call"]
    session = lines[0]
    assert session["settings"]["model"] == sx.MODEL and session["templates"]["decision"]["id"] == "decision.v2"
    assert set(session["versions"]) == {"parkmind", "openai"}
    for record in lines[1:]:
        assert record_request_hash(record) == record["request_hash"]
        assert {"role", "model", "messages", "response", "usage", "latency", "parse_status", "error", "retries",
                "request", "outcome", "seq"} <= set(record)
    assert [r["role"] for r in lines[1:]] == ["decision", "feedback"]
    assert "data:image" not in path.read_text(encoding="utf-8")


def test_replay_constructor_errors(tmp_path):
    with pytest.raises(TranscriptError, match="not found"):
        ReplayDecider(tmp_path / "missing.jsonl")
    empty = tmp_path / "empty.jsonl"
    empty.write_text("", encoding="utf-8")
    with pytest.raises(TranscriptError, match="no LLM calls"):
        ReplayDecider(empty)
