"""Hybrid A*: success, clean failures, exact collision-freedom and a validator-accepted trajectory."""

import math

import numpy as np
import pytest
import shapely

from parkmind.geometry.footprint import footprints
from parkmind.scene.builtin import builtin_scene
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset
from parkmind.search import HybridAStarOptions, gear_grounded_segments, plan_hybrid_astar
from parkmind.search.pieces import sample_pieces
from parkmind.validation import validate


def open_scene(obstacles=(), start=(5.0, 10.0, 0.0), goal=(30.0, 13.0, 0.6), check=True, vehicle="sedan"):
    return Scene.build(name="open", workspace=[[0, 0], [40, 0], [40, 22], [0, 22]], obstacles=list(obstacles),
                       start=list(start), goal=list(goal), vehicle=vehicle_preset(vehicle), check=check)


def assert_exactly_collision_free(scene, result):
    """Dense exact shapely sweep of the searched arcs and of every trajectory knot."""
    dense = sample_pieces(scene.start.as_array(), result.pieces, 0.01).poses
    for poses in (dense, result.trajectory.poses):
        fps = footprints(scene.vehicle, poses)
        assert np.all(shapely.contains(scene.workspace, fps))
        if scene.obstacles:
            assert not np.any(shapely.intersects(fps[:, None], np.array(scene.obstacles, dtype=object)[None, :]))


def assert_trajectory_ok(scene, result):
    tr, veh = result.trajectory, scene.vehicle
    tol = 1 + 1e-9
    assert np.abs(tr.v).max() <= veh.max_speed * tol and np.abs(tr.a).max() <= veh.max_accel * tol
    assert np.abs(tr.delta).max() <= veh.max_steer * tol
    assert np.abs(tr.steer_rate).max() <= veh.max_steer_rate * tol
    assert np.allclose(tr.poses[0], scene.start.as_array(), atol=1e-9)
    assert math.hypot(tr.x[-1] - scene.goal.x, tr.y[-1] - scene.goal.y) < 1e-6
    assert abs(math.remainder(tr.theta[-1] - scene.goal.theta, 2 * math.pi)) < 1e-6
    assert tr.v[-1] == 0.0
    assert int(tr.segment.max()) + 1 == len(result.gear_segments)
    report = validate(scene, tr, gear_grounded_segments(scene, tr))
    assert report.ok, report.summary()


def test_empty_scene():
    scene = open_scene()
    r = plan_hybrid_astar(scene)
    assert r.success and r.status == "found"
    assert r.path.shape[1] == 3 and len(r.directions) == len(r.steering) == len(r.path)
    assert np.allclose(r.path[0], scene.start.as_array())
    assert np.hypot(*(r.path[-1, :2] - scene.goal.as_array()[:2])) < 1e-9
    assert r.path_length >= math.hypot(25.0, 3.0)
    assert r.gear_segments[0][0] == 0 and r.gear_segments[-1][1] == len(r.path) - 1
    assert_exactly_collision_free(scene, r)
    assert_trajectory_ok(scene, r)


def test_walled_off_goal_fails_cleanly():
    scene = open_scene([[[18, 0], [20, 0], [20, 22], [18, 22]]])
    r = plan_hybrid_astar(scene)
    assert not r.success and r.status == "no_path" and r.trajectory is None
    assert r.time < 2.0


def test_gap_narrower_than_the_car_fails_cleanly():
    # 1.84 m gap: the inscribed disc (1.80 m) passes, so the 2-D heuristic is finite, but the
    # 1.85 m wide car cannot: the search itself must run dry or out of budget
    scene = open_scene([[[18, 0], [20, 0], [20, 10.08], [18, 10.08]], [[18, 11.92], [20, 11.92], [20, 22], [18, 22]]],
                       goal=(30.0, 18.0, math.pi / 2))
    r = plan_hybrid_astar(scene, HybridAStarOptions(time_budget=5.0, max_expansions=1500))
    assert not r.success and r.status in ("no_path", "budget_exhausted")


@pytest.mark.parametrize("budget", [{"max_expansions": 3}, {"time_budget": 1e-4}])
def test_budget_exhausted_is_a_status(budget):
    scene = builtin_scene("dead-end-02")
    r = plan_hybrid_astar(scene, HybridAStarOptions(**budget))
    assert not r.success and r.status == "budget_exhausted" and "budget" in r.message


def test_start_and_goal_in_collision():
    block = [[4, 9], [6, 9], [6, 11], [4, 11]]
    r = plan_hybrid_astar(open_scene([block], check=False))
    assert r.status == "start_in_collision" and "obstacles[0]" in r.message
    r = plan_hybrid_astar(open_scene([block], start=(15.0, 10.0, 0.0), goal=(5.0, 10.0, 0.0), check=False))
    assert r.status == "goal_in_collision"


def test_a_model_that_neither_is_the_bicycle_nor_turns_in_place_is_unsupported(monkeypatch):
    from parkmind.kinematics.bicycle import Bicycle

    scene = open_scene(start=(5, 10, 0), goal=(10, 10, 0))
    monkeypatch.setattr(Bicycle, "name", "other-bicycle")  # looks like a new platform without rotations
    r = plan_hybrid_astar(scene)
    assert r.status == "unsupported_vehicle" and not r.success and "turn in place" in r.message


def test_the_car_search_is_unchanged_by_the_robot_primitives():
    """Numbers from the code before in-place rotations existed (commit d610672, same options)."""
    r = plan_hybrid_astar(builtin_scene("angled-01"), HybridAStarOptions(time_budget=1e9, max_expansions=20000))
    assert r.status == "found" and r.expansions == 10 and len(r.trajectory) == 165
    assert r.path_length == pytest.approx(15.831853725600213, abs=1e-9)
    assert r.in_place_rotation == 0.0 and r.trajectory.kinematics == "bicycle"


@pytest.mark.parametrize("transition", ["rolling", "stop"])
def test_tight_bay_reverse_from_the_suite(transition):
    scene = builtin_scene("bay-reverse-05")  # 2.50 m bay, neighbours 0.15 m closer
    r = plan_hybrid_astar(scene, HybridAStarOptions(transition=transition))
    assert r.success, r.message
    assert r.gear_changes >= 1
    assert r.transition == "stop" if transition == "stop" else r.transition in ("rolling", "mixed", "stop")
    assert_exactly_collision_free(scene, r)
    assert_trajectory_ok(scene, r)


def test_options_reject_unknown_and_bad_values():
    with pytest.raises(TypeError):
        HybridAStarOptions(xy_resoluton=0.3)  # typo
    with pytest.raises(TypeError, match="unknown HybridAStarOptions key"):
        HybridAStarOptions.from_mapping({"heading_bin": 72})
    assert HybridAStarOptions.from_mapping({"heading_bins": 36}).heading_bins == 36
    for bad in ({"n_steer": 4}, {"xy_resolution": -1.0}, {"reverse_penalty": 0.5}, {"transition": "smooth"},
                {"primitive_length": 0.3}, {"time_budget": float("nan")}, {"speed_limit": 0.0}):
        with pytest.raises(ValueError):
            HybridAStarOptions(**bad)
    with pytest.raises(AttributeError):
        HybridAStarOptions().xy_resolution = 0.1  # frozen
