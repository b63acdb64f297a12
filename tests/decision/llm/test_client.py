"""Server faults: retried with backoff (not attempts), then a clear ``server: ...`` failure."""

from __future__ import annotations

import time

import pytest

from parkmind.decision.base import DecisionContext
from parkmind.decision.llm import ChatRequest, OpenAIChatClient, RetryPolicy
from parkmind.plan.schema import parse_plan

CTX = DecisionContext(attempt=0, max_attempts=3)


@pytest.mark.parametrize("status", [500, 502, 503, 429, 408])
def test_retryable_status_then_success(server, make_decider, scene, sx, status):
    server.push(sx.error(status, "busy"), sx.plan(sx.GOOD))
    proposal = make_decider().propose(scene, CTX)
    assert proposal.plan == parse_plan({"segments": sx.GOOD}, scene)
    (call,) = proposal.calls  # one logical call, one retry
    assert call.retries == 1 and call.parse_status == "ok"
    assert len(server.requests) == 2 and server.requests[0]["json"] == server.requests[1]["json"]
    assert any(f"HTTP {status}: busy" in n for n in proposal.notes)


def test_retries_exhausted_is_a_clear_failure(server, make_decider, scene, sx):
    server.push(*[sx.error(500, "internal error")] * 3)
    proposal = make_decider().propose(scene, CTX)
    assert proposal.plan is None
    assert proposal.error == "server: HTTP 500: internal error; gave up after 3 tries"
    (call,) = proposal.calls
    assert call.parse_status == "server_error" and call.retries == 2 and call.response is None
    assert len(server.requests) == 3


@pytest.mark.parametrize("action", ["truncate", "invalid_json", "no_choices", "null", "list", "no_message"])
def test_broken_body_then_success(server, make_decider, scene, sx, action):
    bad = {"truncate": sx.Reply(body='{"id": "x", "choices": [', action="truncate"),
           "invalid_json": sx.Reply(body="{this is not json"),
           "no_choices": sx.Reply(body={"id": "x", "object": "chat.completion", "choices": []}),
           "null": sx.Reply(body="null"), "list": sx.Reply(body="[1, 2]"),
           "no_message": sx.Reply(body={"choices": [{"index": 0, "finish_reason": "stop"}]})}[action]
    server.push(bad, sx.plan(sx.GOOD))
    proposal = make_decider().propose(scene, CTX)
    assert proposal.plan is not None and proposal.calls[0].retries == 1


def test_hanging_server_times_out(server, make_decider, scene, sx):
    server.push(sx.Reply(action="hang"), sx.Reply(action="hang"))
    t0 = time.perf_counter()
    proposal = make_decider(timeout=0.3, retry=RetryPolicy(max_retries=1, backoff_initial=0.01)).propose(scene, CTX)
    elapsed = time.perf_counter() - t0
    assert proposal.plan is None
    assert proposal.error == "server: request timed out after 0.3 s; gave up after 2 tries"
    assert 0.5 < elapsed < 3.0
    assert proposal.calls[0].parse_status == "server_error"


def test_connection_refused(make_decider, scene, closed_port_url):
    proposal = make_decider(closed_port_url).propose(scene, CTX)
    assert proposal.plan is None
    assert proposal.error.startswith(f"server: connection to {closed_port_url} failed (")
    assert "refused" in proposal.error.lower() and proposal.error.endswith("gave up after 3 tries")
    assert proposal.calls[0].retries == 2


@pytest.mark.parametrize("status,hint", [(401, "authentication failed"), (403, "authentication failed"),
                                         (404, "check base_url"), (400, "pass temperature=None")])
def test_client_errors_are_not_retried(server, make_decider, scene, sx, status, hint):
    server.push(sx.error(status, "bad temperature" if status == 400 else "nope"))
    proposal = make_decider().propose(scene, CTX)
    assert proposal.plan is None and hint in proposal.error and proposal.error.startswith(f"server: HTTP {status}")
    assert len(server.requests) == 1 and proposal.calls[0].retries == 0


def test_image_rejection_suggests_no_image(server, make_decider, scene, sx):
    server.push(sx.error(400, "this model does not support image input"))
    proposal = make_decider(image=True, image_size_px=256).propose(scene, CTX)
    assert "--no-image" in proposal.error


def test_backoff_schedule_and_retry_after():
    p = RetryPolicy(max_retries=5, backoff_initial=0.5, backoff_factor=2.0, backoff_max=3.0)
    assert [p.delay(k) for k in range(5)] == [0.5, 1.0, 2.0, 3.0, 3.0]
    assert p.delay(0, retry_after=2.5) == 2.5 and p.delay(0, retry_after=60.0) == 3.0
    with pytest.raises(ValueError, match="max_retries"):
        RetryPolicy(max_retries=-1)


def test_retry_after_header_is_honoured(server, sx):
    waits = []
    client = OpenAIChatClient(server.url, sx.FAKE_KEY, timeout=2.0, sleep=waits.append,
                              retry=RetryPolicy(max_retries=2, backoff_initial=0.01, backoff_max=0.2))
    server.push(sx.error(429, "slow down", headers={"Retry-After": "0.15"}), sx.completion("hello"))
    outcome = client.complete(ChatRequest(sx.MODEL, [{"role": "user", "content": "hi"}]))
    assert outcome.ok and outcome.content == "hello" and outcome.retries == 1
    assert waits == [0.15]
    assert outcome.retry_errors == ("HTTP 429: slow down",)
    assert sx.FAKE_KEY not in repr(client)
