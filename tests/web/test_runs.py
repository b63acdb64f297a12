"""Planning runs of the web server: worker processes that do not interfere, results equal to the
CLI's, the LLM path (a scripted OpenAI-compatible server) with its transcript and a replay, a
restart that keeps finished runs, and shutdown."""

from __future__ import annotations

import importlib.util
import json
import sys
import time
from pathlib import Path

from typer.testing import CliRunner

from parkmind.cli.main import app
from parkmind.io import scene_from_dict, scene_to_dict
from parkmind.knowledge.base import EMPTY
from parkmind.scene.builtin import builtin_scene
from parkmind.web.runs import RunManager

runner = CliRunner()
TIMING_KEYS = {"timing", "solve_time", "build_time", "latency", "decide_time", "proposal_notes"}
PLANS = Path(__file__).parents[1] / "ocp" / "plans"


def _without_timing(value):
    """The result JSON without wall-clock times (and the decider notes that quote them)."""
    if isinstance(value, dict):
        return {k: _without_timing(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [_without_timing(v) for v in value]
    return value


def _cli_result(tmp_path: Path, scene: str, *args: str) -> dict:
    out = tmp_path / f"cli-{scene}.json"
    res = runner.invoke(app, ["plan", scene, "--out", str(out), *args])
    assert res.exit_code in (0, 1), res.output
    return json.loads(out.read_text())


def test_two_runs_at_once_do_not_interfere_and_equal_the_cli(web, tmp_path):
    """Two tabs: the method on one scene and a baseline on another, planned at the same time;
    each result is what `parkmind plan` writes for the same scene and options."""
    bay = web.get("/api/scenes/builtin/bay-reverse-01").json()["scene"]
    garage = web.get("/api/scenes/builtin/garage-01").json()["scene"]
    first = web.post("/api/plan", {"scene": bay, "options": {"simulate": True}}).json()
    second = web.post("/api/plan", {"scene": garage, "options": {"planner": "hybrid-astar", "simulate": True}}).json()
    assert first["id"] != second["id"]
    a = web.get(f"/api/runs/{first['id']}/result?wait=300").json()
    b = web.get(f"/api/runs/{second['id']}/result?wait=300").json()
    info_a, info_b = web.wait(first["id"]), web.wait(second["id"])
    assert info_a["started"] < info_b["finished"] and info_b["started"] < info_a["finished"]  # they overlapped
    assert (a["scene"], a["planner"], b["scene"], b["planner"]) == ("bay-reverse-01", "se-llm-ocp", "garage-01", "hybrid-astar")
    assert a["success"] and a["simulation"]["success"]
    assert _without_timing(a) == _without_timing(_cli_result(tmp_path, "bay-reverse-01", "--simulate"))
    assert _without_timing(b) == _without_timing(_cli_result(tmp_path, "garage-01", "--planner", "hybrid-astar", "--simulate"))
    # progress of the method: attempts, the proposal with its rationales, each segment solved
    events = web.get(f"/api/runs/{first['id']}?since=0").json()["events"]
    kinds = [e["event"] for e in events]
    assert kinds[:3] == ["planning", "attempt_started", "proposal"] and kinds[-4:] == ["planned", "simulating", "simulated", "finished"]
    proposal = next(e for e in events if e["event"] == "proposal")
    assert [s["rationale"] for s in proposal["plan"]["segments"]] == [s["rationale"] for s in a["plan"]["segments"]]
    solved = [e for e in events if e["event"] == "segment_solved"]
    assert [e["segment"] for e in solved] == list(range(len(a["plan"]["segments"])))
    assert all(e["success"] and len(e["trajectory"]["t"]) > 1 for e in solved)


def _scripted_server():
    """The scripted OpenAI-compatible server of the LLM decider tests (tests/decision/llm)."""
    spec = importlib.util.spec_from_file_location("scripted_llm", Path(__file__).parents[1] / "decision" / "llm" / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while the file runs
    spec.loader.exec_module(module)
    return module


def test_an_openai_run_records_its_transcript_and_a_replay_reproduces_it(web, tmp_path):
    llm = _scripted_server()
    server = llm.ScriptedServer().start()
    try:
        plan = json.loads((PLANS / "bay-reverse-01.json").read_text())
        server.script.append(llm.plan_reply(plan["segments"]))
        bay = web.get("/api/scenes/builtin/bay-reverse-01").json()["scene"]
        options = {"decider": "openai", "base_url": server.url, "model": llm.MODEL, "image": False, "attempts": 1,
                   "knowledge": "empty"}
        run = web.post("/api/plan", {"scene": bay, "options": options}).json()
        result = web.get(f"/api/runs/{run['id']}/result?wait=300").json()
        info = web.wait(run["id"])
        assert result["success"] and result["decider"]["name"] == "openai" and info["has_transcript"]
        assert result["knowledge_version"] == EMPTY.version and info["options"]["knowledge"] == "empty"
        assert len(server.requests) == 1 and server.requests[0]["path"].endswith("/chat/completions")
        transcript = web.get(f"/api/runs/{run['id']}/transcript")
        assert transcript.status == 200 and transcript.headers["content-type"].startswith("application/x-ndjson")
        # replay: the transcript's text next to the options; no request reaches the LLM server
        replay = web.post("/api/plan", {"scene": bay, "options": {"decider": "replay", "attempts": 1, "knowledge": "empty"},
                                        "transcript": transcript.body.decode()}).json()
        replayed = web.get(f"/api/runs/{replay['id']}/result?wait=300").json()
        assert replayed["success"] and replayed["decider"]["name"] == "replay" and len(server.requests) == 1
        assert replayed["trajectory"] == result["trajectory"]
    finally:
        server.stop()


def test_a_restart_keeps_finished_runs_and_marks_runs_in_flight(tmp_path):
    runs_dir = tmp_path / "runs"
    data = scene_to_dict(builtin_scene("garage-01"))
    first = RunManager(runs_dir, workers=1)
    first.start()
    try:
        done = first.submit(scene_from_dict(data), data, {"planner": "hybrid-astar"})
        deadline = time.monotonic() + 120
        while first.info(done.id)["state"] != "done":
            assert time.monotonic() < deadline
            time.sleep(0.1)
        result = first.result_text(done.id)
    finally:
        first.shutdown()
    # a run a crashed server left "running"
    (runs_dir / "0123456789ab").mkdir()
    (runs_dir / "0123456789ab" / "run.json").write_text(json.dumps({"id": "0123456789ab", "state": "running"}))
    second = RunManager(runs_dir, workers=1)
    second.start()
    try:
        assert second.info(done.id)["state"] == "done" and second.result_text(done.id) == result
        assert second.events(done.id)[0][-1]["event"] == "finished"
        lost = second.info("0123456789ab")
        assert lost["state"] == "interrupted" and "server stopped" in lost["error"]
        assert {r["id"] for r in second.list()} == {done.id, "0123456789ab"}
    finally:
        second.shutdown()


def test_shutdown_interrupts_runs_in_flight(tmp_path):
    manager = RunManager(tmp_path / "runs", workers=1)
    manager.start()
    data = scene_to_dict(builtin_scene("clutter-05"))
    running = manager.submit(scene_from_dict(data), data, {"budget": 300.0})
    queued = manager.submit(scene_from_dict(data), data, {"budget": 300.0})  # one worker: this one waits
    deadline = time.monotonic() + 60
    while manager.info(running.id)["state"] != "running":
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert manager.info(queued.id)["state"] == "queued"
    process = running.process
    manager.shutdown()
    assert not process.is_alive()
    assert manager.info(running.id)["state"] == "interrupted"
    assert manager.info(queued.id)["state"] == "interrupted"
