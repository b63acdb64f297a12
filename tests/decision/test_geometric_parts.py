"""Building blocks of the geometric decider: rollouts, reachability, free-space bound, bridges."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from parkmind.decision.geometric import GeometricOptions
from parkmind.decision.geometric.bridges import bridge_path
from parkmind.decision.geometric.candidates import Candidate, CandidateBuilder, arc_poses, deduplicate
from parkmind.decision.geometric.heuristic import GoalDistance
from parkmind.decision.geometric.reach import Connector, FreeSpace, HotSpot, point_rect_distance
from parkmind.geometry import clearances, in_cfree_many
from parkmind.scene.builtin import builtin_scene


@pytest.fixture(scope="module")
def bay():
    scene = builtin_scene("bay-reverse-01")
    free = FreeSpace(scene)
    return scene, free, Connector(free)


def test_arc_poses_are_exact_circle_points():
    p = arc_poses((1.0, 2.0, 0.3), -1, 0.2, 4.0, 0.1)
    center = np.array([1.0 - 5.0 * math.sin(0.3), 2.0 + 5.0 * math.cos(0.3)])  # left of the heading, R = 5 m
    assert np.allclose(np.hypot(p[:, 0] - center[0], p[:, 1] - center[1]), 5.0)
    travelled = np.sum(np.hypot(*np.diff(p[:, :2], axis=0).T))
    assert travelled == pytest.approx(4.0, rel=1e-3)
    assert p[-1, 2] == pytest.approx(0.3 - 0.2 * 4.0)  # reversing with left steering turns clockwise


def test_fast_free_test_agrees_with_the_exact_one(bay):
    scene, free, _ = bay
    rng = np.random.default_rng(3)
    x0, y0, x1, y1 = scene.bounds
    poses = np.column_stack([rng.uniform(x0, x1, 3000), rng.uniform(y0, y1, 3000), rng.uniform(-3.2, 3.2, 3000)])
    exact = in_cfree_many(scene, poses)
    assert np.array_equal(free.free(poses, 0.0), exact)
    margin = 0.1
    with_margin = free.free(poses, margin)
    c = clearances(scene, poses[with_margin][:300])
    assert np.all(c >= margin - 1e-9)  # never optimistic
    assert not np.any(free.surely_hit(poses[exact]))  # "surely colliding" never flags a free pose


def test_one_margin_fast_path_equals_the_per_margin_path(bay):
    """free_many's shortcut for one shared margin (issue 18) gives what the general path gives:
    the same poses tested with a second margin mixed in (so the general path runs)."""
    scene, free, _ = bay
    rng = np.random.default_rng(5)
    x0, y0, x1, y1 = scene.bounds
    poses = np.column_stack([rng.uniform(x0, x1, 2000), rng.uniform(y0, y1, 2000), rng.uniform(-3.2, 3.2, 2000)])
    for margin in (0.0, 0.1, 0.3):
        uniform = free.free_many(poses, np.full(len(poses), margin))
        mixed = free.free_many(np.vstack([poses, poses[:1]]), np.append(np.full(len(poses), margin), margin + 0.2))
        assert np.array_equal(uniform, mixed[:-1])
        assert 0 < np.count_nonzero(uniform) < len(poses)  # both outcomes occur: the check can fail


def test_arc_poses_straight_and_curved_layout():
    straight = arc_poses((1.0, 2.0, 0.5), 1, 0.0, 2.0, 0.5)
    assert straight.shape == (5, 3)
    assert np.allclose(straight[:, 2], 0.5)
    assert np.allclose(straight[-1, :2], [1.0 + 2.0 * math.cos(0.5), 2.0 + 2.0 * math.sin(0.5)])
    curved = arc_poses((0.0, 0.0, 0.0), 1, 0.5, math.pi, 0.1)
    assert np.allclose(curved[-1], [2.0, 2.0, math.pi / 2])  # a quarter circle of radius 2 m to the left


def test_reachability_of_a_clear_and_of_a_blocked_connection(bay):
    scene, free, conn = bay
    start = scene.start.as_array()
    ahead = start + np.array([8.0, 0.0, 0.0])
    r = conn.reach(start, ahead, 1, 0.1)
    assert r.feasible and r.factor == 1.0 and r.length == pytest.approx(8.0)
    assert r.clearance > 1.0
    # straight into the row of parked cars: every guess collides
    into_cars = np.array([-5.2, -2.5, -math.pi / 2])
    r = conn.reach(start, into_cars, 1, 0.1, need_overlap=True)
    assert not r.feasible and r.colliding > 0.0
    # a hot spot right on the straight path makes the clear connection infeasible
    spot = HotSpot((float(start[0] + 4.0), float(start[1])), 0.3)
    assert not conn.reach(start, ahead, 1, 0.1, (spot,)).feasible


def test_point_rectangle_distance():
    scene = builtin_scene("bay-reverse-01")
    veh = scene.vehicle
    pose = np.array([[0.0, 0.0, 0.0]])
    front = veh.length - veh.rear_overhang
    assert point_rect_distance(veh, pose, (front + 1.0, 0.0))[0] == pytest.approx(1.0)
    assert point_rect_distance(veh, pose, (0.0, 0.0))[0] == 0.0
    assert point_rect_distance(veh, pose, (front + 3.0, veh.half_width + 4.0))[0] == pytest.approx(5.0)


def test_screen_flags_only_connections_the_exact_test_cannot_pass(bay):
    scene, free, conn = bay
    rng = np.random.default_rng(5)
    ok = free.free(np.column_stack([rng.uniform(-15, 15, 400), rng.uniform(-4.5, 5.5, 400), rng.uniform(-3, 3, 400)]), 0.0)
    targets = np.column_stack([rng.uniform(-15, 15, 400), rng.uniform(-4.5, 5.5, 400), rng.uniform(-3, 3, 400)])[ok][:60]
    passes, length, factor, colliding = conn.screen(scene.start.as_array(), targets, True)
    for i in np.flatnonzero(~passes & np.isfinite(colliding))[:15]:
        assert not conn.reach(scene.start.as_array(), targets[i], 1, 0.0).feasible


def test_free_space_distance_is_a_lower_bound_and_sees_walls():
    scene = builtin_scene("l-corridor-01")
    free = FreeSpace(scene)
    gd = GoalDistance(free, scene.goal.as_array()[:2])
    d_start = float(gd.distance(scene.start.as_array()[:2])[0])
    euclid = math.hypot(scene.start.x - scene.goal.x, scene.start.y - scene.goal.y)
    assert d_start > 1.4 * euclid  # around the corner of the L
    assert d_start < 40.0  # and not absurd (the Hybrid A* route is about 29 m)


def test_goal_rollouts_reach_the_goal_in_one_gear():
    scene = builtin_scene("bay-reverse-01")
    o = GeometricOptions()
    free = FreeSpace(scene)
    builder = CandidateBuilder(scene, free, o)
    first = [c for c in builder.tree(scene.goal.as_array(), "goal", gears=(1,), depth=1)]
    assert len(first) >= 10
    conn = Connector(free, o.radius_factors)
    # driven forward out of the goal: the goal is reached from there by one reverse segment
    reachable = [conn.reach(c.array, scene.goal.as_array(), -1, 0.0).feasible for c in first]
    assert np.mean(reachable) > 0.8
    assert all(c.clearance >= (o.swing_margin if c.tight else o.anchor_margin) for c in first)


def test_tight_slot_rollouts_stop_close_to_the_blocking_obstacle():
    """In a tight parallel slot a move out of the goal is blocked after half a metre; the stop
    ``tight_stop`` before the blocking point keeps the few degrees of heading the move gained
    (the pose a final forward correction starts from), and deduplication keeps it apart from
    the ordinary stop 0.2 m away."""
    scene = builtin_scene("parallel-05")
    free = FreeSpace(scene)
    goal = scene.goal.as_array()
    tight_on = CandidateBuilder(scene, free, GeometricOptions()).tree(goal, "goal", gears=(-1,), depth=1)
    tight_off = CandidateBuilder(scene, free, GeometricOptions(tight_stop=0.0)).tree(goal, "goal", gears=(-1,), depth=1)
    tight = [c for c in tight_on if c.tight]
    assert tight and not any(c.tight for c in tight_off)
    turned = max(tight, key=lambda c: abs(c.pose[2] - goal[2]))
    assert math.degrees(abs(turned.pose[2] - goal[2])) >= 5.0
    assert GeometricOptions().swing_margin <= turned.clearance < GeometricOptions().anchor_margin
    kept = deduplicate(tight_on)
    assert turned in kept


def test_deduplication_is_finer_for_tight_stops():
    base = Candidate((0.0, 0.0, 0.0), "goal", 0.2, 1.0)
    near = Candidate((0.2, 0.0, math.radians(6.0)), "goal", 0.06, 1.0)
    assert deduplicate([base, near]) == [base]
    tight = replace(near, tight=True)
    assert deduplicate([base, tight]) == [base, tight]
    assert deduplicate([base, replace(tight, pose=(0.1, 0.0, math.radians(2.0)))]) == [base]


def test_bridge_cusps_split_a_reeds_shepp_path_into_single_gear_pieces():
    a = (0.0, 0.0, 0.0)
    b = (1.0, 2.5, 0.0)  # sideways: needs gear changes
    poses, cusps, pieces = bridge_path(a, b, 5.0)
    assert len(cusps) >= 1 and len(pieces) == len(cusps) + 1
    assert np.allclose(poses[-1, :2], b[:2], atol=1e-6)
    assert sum(pieces) == pytest.approx(float(np.sum(np.hypot(*np.diff(poses[:, :2], axis=0).T))), rel=1e-2)
