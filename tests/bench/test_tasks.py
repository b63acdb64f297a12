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


# -- Table II ablation variants ------------------------------------------------------------------
def _se(entry=None, **kw):
    base = dict(decider=DeciderSpec(), attempts=3)
    if entry is None:  # fixed fields: the key below was computed by the code before ablations existed
        return RunTask("bay-reverse-01", "bay-reverse-01", "0123456789abcdef", "se-llm-ocp", run_index=1,
                       **{**base, "kb_version": "kb-0123456789ab", **kw})
    return _task(entry, planner="se-llm-ocp", **{**base, **kw})


def test_full_method_run_key_is_the_one_recorded_before_ablations():
    assert _se().run_key == "ddbde279e8adfcd847c2"  # old records.jsonl must still resume
    assert "ablation" not in _se().identity()
    assert RunTask("bay-reverse-01", "bay-reverse-01", "0123456789abcdef", "hybrid-astar",
                   kb_version="kb-0123456789ab").run_key == "6fae84549425500161e1"


def test_ablation_is_part_of_the_key_and_the_method():
    keys = {a: _se(ablation=a).run_key for a in tasks_mod.ABLATIONS}
    assert len(set(keys.values()) | {_se().run_key}) == len(keys) + 1
    assert _se(ablation="no-feedback").identity()["ablation"] == "no-feedback"
    assert _se().method == "se-llm-ocp[geometric]"
    assert _se(ablation="no-feedback").method == "se-llm-ocp[geometric,no-feedback]"
    assert _se(ablation="no-knowledge", decider=DeciderSpec("openai", model="m")).method == \
        "se-llm-ocp[openai:m,no-knowledge]"
    assert tasks_mod.new_record(_se(ablation="no-soft-constraints"))["ablation"] == "no-soft-constraints"
    assert tasks_mod.new_record(_se())["ablation"] is None


def test_transcripts_of_variants_do_not_overwrite_the_full_method():
    assert tasks_mod.transcript_name("s", 2) == "s__r2.jsonl"  # unchanged for the full method
    assert tasks_mod.transcript_name("s", 2, "no-feedback") == "s__no-feedback__r2.jsonl"


@pytest.fixture
def kb_file(tmp_path):
    kb = tmp_path / "kb.json"
    kb.write_text(json.dumps({"entries": [{"id": "k1", "scene_description": "bays",
                                           "when": [{"feature": "goal_kind", "in": ["perpendicular_bay"]}],
                                           "allowed": ["final_mode:reverse"]}]}))
    from parkmind.knowledge.store import load_knowledge

    return str(kb), load_knowledge(kb)


def test_variant_planners_get_the_switch(angled, kb_file):
    from parkmind.knowledge.base import EMPTY

    path, kb = kb_file
    kw = dict(kb_path=path, kb_version=kb.version)
    full = tasks_mod.build_planner(_se(angled, **kw))
    assert full.options.feedback and full.options.plan.grounding.soft_constraints and full.knowledge == kb
    nofb = tasks_mod.build_planner(_se(angled, ablation="no-feedback", **kw))
    assert nofb.options.feedback is False and nofb.options.plan.grounding.soft_constraints and nofb.knowledge == kb
    nosoft = tasks_mod.build_planner(_se(angled, ablation="no-soft-constraints", **kw))
    assert nosoft.options.feedback and nosoft.options.plan.grounding.soft_constraints is False
    assert nosoft.options.max_attempts == full.options.max_attempts == 3  # same attempt budget
    # no-knowledge: the empty base even when a kb path is given (build_tasks also drops it)
    nokb = tasks_mod.build_planner(_se(angled, ablation="no-knowledge", kb_path=path, kb_version=EMPTY.version))
    assert nokb.knowledge.entries == () and nokb.options.feedback and nokb.options.plan.grounding.soft_constraints


def test_the_switches_reach_the_online_loop(angled, monkeypatch):
    import parkmind.planning.se_llm_ocp as se_mod

    seen = []

    def fake_online(scene, decider, options, knowledge):
        seen.append(options)
        raise RuntimeError("captured")

    monkeypatch.setattr(se_mod, "run_online", fake_online)
    rec = execute(_se(angled, ablation="no-feedback"))
    assert rec["method"] == "se-llm-ocp[geometric,no-feedback]" and rec["ablation"] == "no-feedback"
    assert rec["outcome"] == "crashed" and "captured" in rec["error"]["message"]
    execute(_se(angled, ablation="no-soft-constraints"))
    execute(_se(angled))
    assert [(o.feedback, o.plan.grounding.soft_constraints) for o in seen] == [(False, True), (True, False), (True, True)]


def test_bad_ablations_in_a_task(angled):
    from parkmind.errors import ConfigError

    with pytest.raises(ConfigError, match="unknown ablation.*choose from no-knowledge, no-feedback, no-soft-constraints"):
        tasks_mod.build_planner(_se(angled, ablation="no-ocp"))
    with pytest.raises(ConfigError, match="applies to se-llm-ocp only"):
        tasks_mod.build_planner(_task(angled, ablation="no-feedback"))
