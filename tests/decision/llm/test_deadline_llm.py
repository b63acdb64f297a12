"""The planning budget is a deadline the LLM path honours: a server that sleeps cannot hold a run
past its budget (each request's timeout and every retry fit the time left), and the run still
writes its result (status budget_exhausted) and its transcript."""

from __future__ import annotations

import json
import time

from typer.testing import CliRunner

from parkmind.cli.main import app
from parkmind.deadline import Deadline, deadline_scope

SLACK = 1.0  # [s] the promise: budget + 1 s


def test_each_request_and_retry_fits_the_time_left(server, make_decider, scene, sx):
    server.push(*[sx.Reply(action="hang") for _ in range(4)])
    decider = make_decider(timeout=60.0, retry=sx.FAST_RETRY)
    from parkmind.decision.base import DecisionContext

    t0 = time.perf_counter()
    with deadline_scope(Deadline.after(1.0)):
        proposal = decider.propose(scene, DecisionContext(attempt=0, max_attempts=3))
    elapsed = time.perf_counter() - t0
    assert elapsed < 1.0 + SLACK, elapsed
    assert proposal.plan is None and "time budget exhausted" in proposal.error


def test_cli_plan_with_a_sleeping_server_ends_within_budget(server, sx, tmp_path, monkeypatch):
    monkeypatch.setenv("PARKMIND_API_KEY", sx.FAKE_KEY)
    server.push(*[sx.Reply(action="hang") for _ in range(20)])
    out, record = tmp_path / "r.json", tmp_path / "t.jsonl"
    budget = 3.0
    t0 = time.perf_counter()
    res = CliRunner().invoke(app, ["plan", "bay-reverse-01", "--decider", "openai", "--base-url", server.url,
                                   "--model", sx.MODEL, "--no-image", "--budget", str(budget), "--llm-timeout", "60",
                                   "--llm-retries", "3", "--out", str(out), "--record", str(record)])
    elapsed = time.perf_counter() - t0
    assert res.exit_code == 1, res.output
    assert elapsed < budget + SLACK, elapsed
    data = json.loads(out.read_text())
    assert data["status"] == "budget_exhausted" and data["success"] is False
    assert "time budget exhausted" in data["message"]
    assert record.exists() and record.read_text().strip()  # the transcript of the timed-out request


def test_llm_options_are_checked(tmp_path):
    res = CliRunner().invoke(app, ["plan", "bay-reverse-01", "--llm-retries", "-1"])
    assert res.exit_code == 2
