import json
from dataclasses import replace

import pytest

import parkmind.bench.tasks as tasks_mod
from parkmind.bench.suite import resolve_suite
from parkmind.bench.tasks import DeciderSpec, RunTask, execute
from parkmind.io import load_scene
from parkmind.trajectory import Trajectory


@pytest.fixture(scope="module")
def angled():
    return resolve_suite("angled-01")[0]


def _task(entry, **kw):
    return RunTask(entry.id, entry.spec, entry.hash, kw.pop("planner", "hybrid-astar"), **kw)


def test_run_key_is_stable_and_covers_the_outcome_fields(angled):
    t = _task(angled)
    assert t.run_key == _task(angled).run_key and len(t.run_key) == 20
    changed = [replace(t, budget=30.0), replace(t, simulate=True), replace(t, run_index=1),
               replace(t, scene_hash="0" * 16), replace(t, planner="ha-ocp"), replace(t, kb_version="kb-other"),
               replace(t, decider=DeciderSpec("openai", model="m"))]
    assert len({c.run_key for c in changed} | {t.run_key}) == len(changed) + 1
    # where files are read or written does not change what the run is
    assert replace(t, kb_path="/elsewhere/kb.json", transcript_dir="/tmp/x").run_key == t.run_key
    assert DeciderSpec("openai", base_url="http://a", model="m").identity() == \
        DeciderSpec("openai", base_url="http://b", model="m").identity()


def test_execute_records_planning_execution_and_cost(angled):
    rec = execute(_task(angled, simulate=True))
    json.dumps(rec, allow_nan=False)  # strict JSON
    assert rec["outcome"] == "validated" and rec["error"] is None
    assert rec["planning"]["success"] and rec["planning"]["status"] == "validated"
    m = rec["planning"]["metrics"]
    assert m["terminal_position_error"] is None  # HA*: no continuous terminal pose (paper's "---")
    assert rec["execution"]["status"] == "reached" and rec["execution"]["collided"] is False
    scene = load_scene("angled-01")
    traj = Trajectory.from_dict(rec["trajectory"], scene.origin)
    assert abs(traj.x[-1] - scene.goal.x) < 1e-6 and abs(traj.y[-1] - scene.goal.y) < 1e-6
    cost = rec["cost"]
    assert cost["wall_time"] > 0 and cost["cpu_time"] > 0 and cost["peak_rss_mb"] >= cost["rss_start_mb"] > 0
    assert rec["scene"]["family"] == "angled" and rec["scene"]["obstacles"] == len(scene.obstacles)
    assert rec["host"]["executor"] == "inline" and rec["knowledge_version"].startswith("kb-")


def test_without_simulate_nothing_is_executed(angled):
    rec = execute(_task(angled))
    assert rec["outcome"] == "validated" and rec["execution"] is None


def test_failed_plan_is_not_executed(angled):
    rec = execute(_task(angled, simulate=True, budget=1e-4))
    assert rec["outcome"] == "failed" and rec["planning"]["status"] == "budget_exhausted"
    assert rec["execution"] is None and rec["error"] is None


def test_an_exception_becomes_a_crashed_record(angled, monkeypatch):
    class Boom:
        def plan(self, scene, *, budget):
            raise ZeroDivisionError("injected")

    monkeypatch.setattr(tasks_mod, "build_planner", lambda task: Boom())
    rec = execute(_task(angled))
    assert rec["outcome"] == "crashed" and rec["planning"] is None
    err = rec["error"]
    assert err["stage"] == "plan" and err["type"] == "ZeroDivisionError" and "injected" in err["traceback"]
    assert rec["cost"]["wall_time"] >= 0


def test_scene_that_changed_since_the_suite_was_read_crashes(angled):
    rec = execute(replace(_task(angled), scene_hash="0" * 16))
    assert rec["outcome"] == "crashed" and rec["error"]["stage"] == "load" and "changed" in rec["error"]["message"]


def test_plugin_planners(angled, fake_planners):
    rec = execute(_task(angled, planner=f"{fake_planners}:raising"))  # delegates to HA* except on garage-01
    assert rec["outcome"] == "validated"
    rec = execute(_task(angled, planner=f"{fake_planners}:not_a_planner"))
    assert rec["outcome"] == "crashed" and rec["error"]["stage"] == "setup" and "not a parkmind Planner" in rec["error"]["message"]
    rec = execute(_task(angled, planner="no_such_module_xyz:f"))
    assert rec["outcome"] == "crashed" and "cannot import" in rec["error"]["message"]


def test_knowledge_base_version_is_checked(angled, tmp_path):
    kb = tmp_path / "kb.json"
    kb.write_text('{"entries": []}')
    ok = execute(_task(angled, planner="se-llm-ocp", decider=DeciderSpec(), attempts=1, kb_path=str(kb), budget=1e-3))
    assert ok["outcome"] != "crashed"  # empty file = the empty base's version
    bad = execute(_task(angled, planner="se-llm-ocp", decider=DeciderSpec(), attempts=1, kb_path=str(kb),
                        kb_version="kb-000000000000", budget=1e-3))
    assert bad["outcome"] == "crashed" and "knowledge base" in bad["error"]["message"]


def test_decider_determinism():
    assert DeciderSpec("geometric").deterministic
    assert not DeciderSpec("openai", model="m").deterministic
    assert DeciderSpec("replay", transcript="file.jsonl").deterministic
