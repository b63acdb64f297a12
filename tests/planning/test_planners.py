"""Every planner behind the common interface: validated where it should work, clean failures
where it cannot (walled-off goal, tiny budget), and the JSON of ``parkmind plan``."""

import json
import math

import numpy as np
import pytest

from parkmind.io.results import dumps_result
from parkmind.planning import PLANNERS, PlannerResult, make_planner
from parkmind.planning.direct_ocp import holonomic_guess
from parkmind.planning.grid_astar import grid_astar
from parkmind.planning.smc_ocp import ANCHOR_FRACTIONS, sparse_plan
from parkmind.scene import Scene, vehicle_preset
from parkmind.scene.builtin import builtin_scene
from parkmind.scene.pose import wrap_angle
from parkmind.search import HybridAStarOptions, plan_hybrid_astar
from parkmind.validation import validate

EASY = builtin_scene("angled-01")  # one forward arc into a 45-degree bay: every planner should manage
COMMON_KEYS = {"format", "scene", "success", "status", "message", "plan", "grounding", "trajectory", "validation",
               "metrics", "timing", "segments", "planner", "attempts", "diagnostics"}
WALLED = Scene.build(name="walled", workspace=[[0, 0], [30, 0], [30, 12], [0, 12]],
                     obstacles=[[[14, 0], [15, 0], [15, 12], [14, 12]]], start=[3, 6, 0], goal=[25, 6, 0],
                     vehicle=vehicle_preset("sedan"))


@pytest.fixture(scope="module")
def easy_results():
    return {name: make_planner(name).plan(EASY, budget=60.0) for name in PLANNERS}


@pytest.mark.parametrize("name", PLANNERS)
def test_validated_on_an_easy_scene(easy_results, name):
    res = easy_results[name]
    assert isinstance(res, PlannerResult) and res.planner == name
    assert res.success and res.status == "validated", res.message
    assert res.validation.ok and res.trajectory is not None and res.metrics is not None
    # success really means: the common validator accepts it against the reported grounding
    assert validate(EASY, res.trajectory, res.grounded).ok
    tr = res.trajectory
    assert math.hypot(tr.x[-1] - EASY.goal.x, tr.y[-1] - EASY.goal.y) <= 0.05
    assert res.timing["total"] > 0.0 and res.timing["budget"] == 60.0


@pytest.mark.parametrize("name", PLANNERS)
def test_json_has_the_common_keys(easy_results, name):
    d = easy_results[name].to_dict(EASY)
    assert COMMON_KEYS <= set(d)
    assert d["planner"] == name and d["scene"] == EASY.name and d["success"] is True
    assert ("decider" in d) == (name == "se-llm-ocp")
    assert len(d["grounding"]) >= 1 and d["grounding"][-1]["is_final"]
    json.loads(dumps_result(d))  # strict JSON


def test_se_llm_ocp_json_matches_the_online_result(easy_results):
    res = easy_results["se-llm-ocp"]
    online = res.raw.to_dict(EASY)
    d = res.to_dict(EASY)
    assert set(online) - {"format"} <= set(d)
    for key in ("success", "plan", "grounding", "segments", "decider", "knowledge_version", "attempts"):
        assert d[key] == online[key], key
    assert len(d["attempts"]) >= 1 and d["decider"]["name"] == "geometric"


def test_hybrid_astar_terminal_errors_are_not_applicable(easy_results):
    d = easy_results["hybrid-astar"].to_dict(EASY)
    assert d["metrics"]["terminal_position_error"] is None
    assert d["metrics"]["terminal_heading_error_deg"] is None
    assert d["metrics"]["gear_shifts"] == 0 and d["plan"] is None and d["segments"] == []
    for name in ("direct-ocp", "ha-ocp", "smc-ocp", "se-llm-ocp"):
        assert easy_results[name].to_dict(EASY)["metrics"]["terminal_position_error"] is not None


def test_signed_ocp_baselines_report_their_solve(easy_results):
    for name in ("direct-ocp", "ha-ocp"):
        res = easy_results[name]
        seg = res.to_dict(EASY)["segments"]
        assert len(seg) == 1 and seg[0]["kind"] == "signed" and seg[0]["status"] == "solved"
        assert res.diagnostics["ocp_status"] == "solved" and res.diagnostics["N"] >= 40
        assert {"ocp", "solver", "build", "validation"} <= set(res.timing)
    assert easy_results["direct-ocp"].diagnostics["grid_status"] == "found"
    assert easy_results["ha-ocp"].diagnostics["search_status"] == "found"


def test_smc_ocp_uses_four_anchors_per_gear(easy_results):
    res = easy_results["smc-ocp"]
    ha = res.raw["search"]
    assert len(res.plan) == len(ANCHOR_FRACTIONS) * (ha.gear_changes + 1)
    assert res.plan.segments[-1].anchor == EASY.goal
    d = res.to_dict(EASY)
    assert d["plan"] is not None and len(res.segments) == len(res.plan)
    assert d["backtracked"] == res.raw["plan"].to_dict(EASY)["backtracked"] == res.diagnostics["backtracked"]


@pytest.mark.parametrize("name", PLANNERS)
def test_walled_off_goal_is_a_clean_failure(name):
    res = make_planner(name).plan(WALLED, budget=4.0)
    assert not res.success and res.status not in ("validated", "error")
    assert res.message
    assert res.validation is None or not res.validation.ok
    if name != "se-llm-ocp":
        assert res.status == "no_path"
    json.loads(dumps_result(res.to_dict(WALLED)))


@pytest.mark.parametrize("name", PLANNERS)
def test_tiny_budget_is_budget_exhausted(name):
    res = make_planner(name).plan(EASY, budget=1e-3)
    assert not res.success and res.status == "budget_exhausted", res.message
    assert "budget" in res.message
    assert res.timing["total"] < 10.0


def test_sparse_plan_anchors_lie_on_the_search_trajectory():
    scene = builtin_scene("bay-reverse-01")
    ha = plan_hybrid_astar(scene, HybridAStarOptions(time_budget=5.0))
    plan = sparse_plan(scene, ha.trajectory)
    gears = ha.gear_changes + 1
    assert len(plan) == 4 * gears
    modes = [s.mode for s in plan.segments]
    assert all(len(set(modes[4 * g : 4 * g + 4])) == 1 for g in range(gears))
    assert modes[0] != modes[4]  # a gear change between the anchor groups
    poses = ha.trajectory.poses
    for seg in plan.segments[:-1]:
        assert np.min(np.hypot(poses[:, 0] - seg.anchor.x, poses[:, 1] - seg.anchor.y)) < 1e-9
    assert plan.segments[-1].anchor == scene.goal


def test_holonomic_guess_matches_the_end_headings_and_places_one_cusp():
    scene = builtin_scene("bay-reverse-01")  # heading +x at the start, backed into the bay at the goal
    path = grid_astar(scene)
    poses, directions, info = holonomic_guess(scene, path)
    assert info["direction_start"] == 1 and info["direction_goal"] == -1 and info["cusp_s"] is not None
    assert poses[0] == pytest.approx(scene.start.as_array())
    assert abs(wrap_angle(poses[-1, 2] - scene.goal.theta)) < 1e-9
    assert poses[-1, :2] == pytest.approx([scene.goal.x, scene.goal.y])
    assert directions[0] == 1 and directions[-1] == -1 and np.count_nonzero(np.diff(directions)) == 1
    assert np.max(np.abs(np.diff(poses[:, 2]))) < 0.5  # continuous heading (the half turn is blended)


def test_the_hybrid_astar_planner_accepts_the_robot():
    planner = make_planner("hybrid-astar")
    assert "diffdrive" in planner.platforms
    res = planner.plan(builtin_scene("robot-dock-01"), budget=20.0)
    assert res.success, res.message
