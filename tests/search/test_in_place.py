"""Hybrid A* for platforms that turn in place: rotation primitives, sweep checks, robot scenes."""

import math

import numpy as np
import pytest

from parkmind.scene.builtin import builtin_scene
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset
from parkmind.search import gear_grounded_segments, plan_hybrid_astar
from parkmind.search.collision import SegmentChecker
from parkmind.search.in_place import Motion, merge_motions, motion_gears, rotation_ok, time_parametrize_motions
from parkmind.validation import validate


def box_scene(width, height, start, goal):
    return Scene.build(name="box", workspace=[[0, 0], [width, 0], [width, height], [0, height]], obstacles=[],
                       start=list(start), goal=list(goal), vehicle=vehicle_preset("diffdrive"))


def assert_valid(scene, result):
    tr = result.trajectory
    assert tr.kinematics == "diffdrive" and "omega" in tr.fields and "delta" not in tr.fields
    assert np.allclose(tr.poses[0], scene.start.as_array(), atol=1e-9)
    assert math.hypot(tr.x[-1] - scene.goal.x, tr.y[-1] - scene.goal.y) < 1e-6
    assert abs(math.remainder(tr.theta[-1] - scene.goal.theta, 2 * math.pi)) < 1e-6
    report = validate(scene, tr, gear_grounded_segments(scene, tr))
    assert report.ok, report.summary()


def test_robot_partition_plans_reverse_then_forward_with_in_place_rotations():
    scene = builtin_scene("robot-partition")
    r = plan_hybrid_astar(scene)
    assert r.success, r.message
    assert_valid(scene, r)
    assert r.in_place_rotation > math.radians(30.0)
    tr = r.trajectory
    still = np.abs(tr.v) < 1e-12
    assert np.any(still & (np.abs(tr.omega) > 0.1))  # a rotation with zero translation speed
    assert tr.v[np.abs(tr.v) > 1e-9][0] < 0.0 and r.gear_changes >= 1  # leaves the dead end in reverse


def test_a_turn_only_possible_in_place_is_found_and_validates():
    # 1.3 m x 1.3 m box: the 0.8 m x 0.6 m robot (circumradius 0.5 m) can only rotate where it stands
    scene = box_scene(1.3, 1.3, (0.65, 0.65, 0.0), (0.65, 0.65, math.pi / 2))
    r = plan_hybrid_astar(scene)
    assert r.success, r.message
    assert r.path_length < 0.3 and r.in_place_rotation == pytest.approx(math.pi / 2, abs=1e-9)
    assert_valid(scene, r)


def test_a_rotation_blocked_by_walls_is_rejected():
    scene = box_scene(3.0, 0.75, (1.5, 0.375, 0.0), (2.0, 0.375, 0.0))  # 0.75 m corridor, 0.6 m robot
    checker = SegmentChecker(scene, reach=1.0, cap=0.5)
    pose = scene.start.as_array()
    ok_small, _ = rotation_ok(checker, None, pose, math.radians(5.0), 0.05, 0.02, 0.2)
    ok_quarter, _ = rotation_ok(checker, None, pose, math.pi / 2, 0.05, 0.02, 0.2)
    assert ok_small and not ok_quarter


def test_motions_merge_and_gears():
    ms = merge_motions([Motion(0, rotation=0.2), Motion(0, rotation=0.1), Motion(-1, 0.0, 1.0), Motion(-1, 0.0, 0.5),
                        Motion(0, rotation=-0.3), Motion(1, 1.0, 1.0)])
    assert ms == [Motion(0, rotation=pytest.approx(0.3)), Motion(-1, 0.0, 1.5), Motion(0, rotation=-0.3),
                  Motion(1, 1.0, 1.0)]
    assert motion_gears(ms) == [0, 0, 1, 1]  # a rotation joins the gear that follows it


def test_time_parametrisation_respects_the_robot_limits():
    scene = box_scene(10.0, 10.0, (2.0, 5.0, 0.0), (5.0, 5.0, 0.0))
    veh = scene.vehicle
    tr = time_parametrize_motions(scene, [Motion(0, rotation=1.0), Motion(1, 1.0, 2.0), Motion(-1, 0.0, 1.0)],
                                  None, 0.1)
    tol = 1 + 1e-9
    assert np.abs(tr.v).max() <= veh.max_speed * tol and np.abs(tr.omega).max() <= veh.max_yaw_rate * tol
    assert np.abs(tr.a).max() <= veh.max_accel * tol and np.abs(tr.yaw_accel).max() <= veh.max_yaw_accel * tol
    assert tr.v[0] == 0.0 and tr.v[-1] == 0.0 and list(np.unique(tr.segment)) == [0, 1]

