"""Closed-loop runs on references integrated in closed form (see conftest.py)."""

import json
import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from parkmind.control import ControllerParams, Disturbances, simulate
from parkmind.errors import ParkmindError
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import DIFFDRIVE, SEDAN
from parkmind.trajectory import Trajectory

P = ControllerParams()
HW = SEDAN.half_width


@pytest.mark.parametrize("v", [0.3, -0.3], ids=["forward", "reverse"])
def test_straight_reference_ends_at_the_goal(make_reference, make_scene, v):
    ref = make_reference([(v, 0.0, 30.0)])  # 9 m
    r = simulate(make_scene(ref), ref)
    assert r.success and r.status == "reached"
    assert r.final_position_error < 0.01 and r.final_heading_error_deg < 0.01
    assert r.max_lateral_error < 1e-6
    assert np.all(np.sign(r.v) * np.sign(v) >= 0)  # never the wrong gear
    assert r.v[-1] == 0.0  # a full stop at the goal
    assert r.segments_completed == r.segments_total == 1
    assert isinstance(r.trajectory, Trajectory) and len(r.trajectory) == len(r.t)


@pytest.mark.parametrize("v", [0.3, -0.3], ids=["forward", "reverse"])
def test_initial_lateral_offset_is_corrected(make_reference, make_scene, v):
    ref = make_reference([(v, 0.0, 60.0)])
    r = simulate(make_scene(ref), ref, disturbances=Disturbances(initial_offset=(0.0, 0.3, 0.0)))
    assert r.status == "reached"
    assert abs(r.lateral_error[0]) == pytest.approx(0.3)
    assert np.all(np.abs(r.lateral_error[r.t > 40.0]) < 0.01)
    # reverse (heading gain 4, damping 0.74): overshoot below 1 cm
    overshoot = np.max(-np.sign(r.lateral_error[0]) * r.lateral_error)
    assert overshoot < 0.01


def test_circular_arc_keeps_the_lateral_error_small(make_reference, make_scene):
    # 3 s straight, then a steering step to 0.35 rad (R = 7.4 m) held for a 9 m arc (70 degrees)
    ref = make_reference([(0.3, 0.0, 3.0), (0.3, 0.35, 30.0)])
    r = simulate(make_scene(ref), ref)
    assert r.status == "reached"
    assert r.max_lateral_error < 0.005  # [m] the bound: 5 mm (measured 0.2 mm)
    assert r.max_heading_error_deg < 0.5  # [deg] (measured 0.07)
    assert r.final_position_error < 0.01
    on_arc = (r.t > 10.0) & (r.v > 0.29)
    assert np.allclose(r.delta[on_arc], 0.35, atol=2e-3)  # the executed steering is the arc's


@pytest.mark.parametrize("v,sign", [(0.3, 1.0), (-0.3, -1.0)], ids=["forward", "reverse"])
def test_steering_bias_gives_the_stanley_steady_state_offset(make_reference, make_scene, v, sign):
    # equilibrium of both laws with wheels misaligned by b: e = +-(u / k) tan(b) (left of travel > 0)
    b = 0.05
    ref = make_reference([(v, 0.0, 80.0)])
    r = simulate(make_scene(ref), ref, disturbances=Disturbances(steering_bias=b))
    steady = (r.t > 50.0) & (r.t < 70.0)
    expected = sign * P.cruise_speed / P.stanley_gain * math.tan(b)
    assert np.allclose(r.lateral_error[steady], expected, rtol=0.03)
    assert r.status == "reached"


def test_cusp_stops_then_reverses_and_finishes(make_reference, make_scene):
    ref = make_reference([(0.3, 0.0, 10.0), (0.3, 0.3, 15.0), (-0.3, -0.3, 15.0), (-0.3, 0.0, 10.0)])
    cusp = np.array([ref.x[250], ref.y[250]])  # knot 250 = 25 s: the v = 0 cusp knot
    assert ref.v[250] == 0.0
    r = simulate(make_scene(ref), ref)
    assert r.status == "reached" and r.segments_completed == 2
    switch = int(np.flatnonzero(np.diff(r.segment))[0]) + 1  # first knot of the reverse segment
    assert r.v[switch] == 0.0 and r.v[switch - 1] >= 0.0  # switched only once stopped
    assert np.hypot(r.x[switch] - cusp[0], r.y[switch] - cusp[1]) < P.stop_distance + 0.01
    assert np.all(r.v[:switch] >= 0.0) and np.all(r.v[switch:] <= 0.0)
    moving = np.sign(r.v[np.abs(r.v) > 1e-9])
    assert np.count_nonzero(np.diff(moving)) == 1  # exactly one gear change
    # the car steers towards the reverse arc's -0.3 rad at standstill before it moves off
    moving_off = switch + int(np.flatnonzero(r.v[switch:] != 0.0)[0])
    assert moving_off - switch >= 3 and r.delta[moving_off - 1] - r.delta[switch] < -0.15
    assert abs(r.delta[moving_off - 1] + 0.3) <= P.align_tolerance
    assert r.max_lateral_error < 0.02
    assert r.final_position_error < 0.02 and r.final_heading_error_deg < 0.5


def test_the_car_stops_and_steers_where_the_reference_does(make_reference, make_scene):
    ref = make_reference([(0.3, -0.3, 8.0), (0.0, 0.45, 1.5), (0.3, 0.45, 10.0)])  # steers at standstill
    stop = np.array([ref.x[80], ref.y[80]])
    r = simulate(make_scene(ref), ref)
    assert r.status == "reached" and r.segments_total == 2
    switch = int(np.flatnonzero(np.diff(r.segment))[0]) + 1
    assert r.v[switch] == 0.0 and np.hypot(r.x[switch] - stop[0], r.y[switch] - stop[1]) < 0.02
    assert r.max_lateral_error < 1e-3 and r.max_heading_error_deg < 0.1
    rolling = simulate(make_scene(ref), ref, ControllerParams(stop_at_reference_stops=False))
    assert rolling.segments_total == 1 and np.all(np.abs(rolling.v[(rolling.t > 5) & (rolling.t < 15)]) > 0.01)
    assert rolling.max_lateral_error > 3e-3 and rolling.max_heading_error_deg > 0.5  # steering while moving


def test_progress_does_not_jump_on_a_self_crossing_reference(make_reference, make_scene):
    delta = math.atan(SEDAN.wheelbase / 5.0)  # the tightest circle; 1.1 turns: the end passes the start
    ref = make_reference([(0.3, delta, 1.1 * 2 * math.pi * 5.0 / 0.3)])
    r = simulate(make_scene(ref), ref)
    assert r.status == "reached"
    length = np.sum(np.hypot(np.diff(r.x), np.diff(r.y)))
    assert length == pytest.approx(1.1 * 2 * math.pi * 5.0, rel=0.01)


def _footprint(pose):
    """The sedan footprint, computed here independently of parkmind.geometry."""
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    rear, front = -SEDAN.rear_overhang, SEDAN.length - SEDAN.rear_overhang
    body = [(rear, -HW), (front, -HW), (front, HW), (rear, HW)]
    return Polygon([(x + c * bx - s * by, y + s * bx + c * by) for bx, by in body])


def _sat_depth(a: Polygon, b: Polygon) -> float:
    """Penetration depth of two convex polygons: the smallest overlap over the edge normals."""
    pa, pb = np.asarray(a.exterior.coords)[:-1], np.asarray(b.exterior.coords)[:-1]
    best = math.inf
    for poly in (pa, pb):
        for e in np.roll(poly, -1, axis=0) - poly:
            n = np.array([-e[1], e[0]]) / np.hypot(*e)
            qa, qb = pa @ n, pb @ n
            best = min(best, qa.max() - qb.min(), qb.max() - qa.min())
    return max(best, 0.0)


def _narrow_pass_scene(make_reference, make_scene):
    ref = make_reference([(0.3, 0.0, 40.0)])  # 12 m along y = 0
    box = [[8.0, HW + 0.05], [14.0, HW + 0.05], [14.0, HW + 1.0], [8.0, HW + 1.0]]  # 5 cm left of the car
    return ref, make_scene(ref, obstacles=[box]), Polygon(box)


def test_passing_5cm_from_an_obstacle_is_collision_free(make_reference, make_scene):
    ref, scene, _ = _narrow_pass_scene(make_reference, make_scene)
    r = simulate(scene, ref)
    assert r.success and r.collision is None


def test_steering_bias_makes_the_5cm_pass_a_collision_at_the_right_time(make_reference, make_scene):
    ref, scene, box = _narrow_pass_scene(make_reference, make_scene)
    dist = Disturbances(steering_bias=0.15)  # steady offset (u/k) tan(b) = 5.7 cm > 5 cm
    full = simulate(scene, ref, disturbances=dist, stop_on_collision=False)
    hits = [k for k in range(len(full.t)) if _footprint((full.x[k], full.y[k], full.theta[k])).intersects(box)]
    assert hits, "the biased run must touch the box"
    first = hits[0]
    c = full.collision
    assert full.status == "collision" and not full.success
    assert c.kind == "obstacle" and c.obstacle == 0
    assert c.time == pytest.approx(full.t[first])
    assert c.pose == pytest.approx((full.x[first], full.y[first], full.theta[first]))
    assert full.t[first - 1] < c.contact_time <= c.time
    assert c.depth == pytest.approx(_sat_depth(_footprint(c.pose), box), abs=1e-9)

    stopped = simulate(scene, ref, disturbances=dist)  # default: the run ends at the first collision
    assert stopped.t[-1] == pytest.approx(c.time) and stopped.collision.time == c.time
    n = len(stopped.t)
    np.testing.assert_array_equal(stopped.x, full.x[:n])


def test_leaving_the_workspace_is_a_boundary_violation(make_reference):
    ref = make_reference([(0.3, 0.0, 30.0)])  # 9 m; the workspace ends at x = 8
    scene = Scene.build(
        name="short", workspace=[[-2.0, -3.0], [8.0 + 3.6, -3.0], [8.0 + 3.6, 3.0], [-2.0, 3.0]], obstacles=[],
        start=[0.0, 0.0, 0.0], goal=[8.0, 0.0, 0.0], vehicle=SEDAN,
    )  # fmt: skip
    r = simulate(scene, ref)
    assert r.status == "boundary" and r.collision.kind == "boundary" and r.collision.obstacle is None
    front = r.collision.pose[0] + SEDAN.length - SEDAN.rear_overhang
    assert front > 11.6 and front - 11.6 < 0.02 and r.collision.depth == pytest.approx(front - 11.6, abs=1e-9)


def test_goal_missed_timeout_and_validation_flag(make_reference, make_scene):
    ref = make_reference([(0.3, 0.0, 20.0)])
    scene = make_scene(ref)
    far_goal = Scene.build(
        name="far", workspace=[list(p) for p in scene.workspace.exterior.coords[:-1]], obstacles=[],
        start=[0.0, 0.0, 0.0], goal=[ref.x[-1] - 0.6, 0.0, 0.0], vehicle=SEDAN,
    )  # fmt: skip
    r = simulate(far_goal, ref)
    assert r.status == "goal_missed" and not r.success and r.final_position_error == pytest.approx(0.6, abs=0.01)
    t = simulate(scene, ref, time_limit=5.0)
    assert t.status == "timeout" and not t.success and t.duration == pytest.approx(5.0)
    assert r.time_limit > 3 * ref.duration  # default: 3x the profile duration + 10 s
    nv = simulate(scene, ref, plan_validated=False)
    assert nv.status == "reached" and not nv.success


def test_start_in_collision_is_reported_at_t0(make_reference, make_scene):
    ref = make_reference([(0.3, 0.0, 10.0)])
    scene = make_scene(ref, obstacles=[[[10.0, 10.0], [11.0, 10.0], [11.0, 11.0]]])
    r = simulate(scene, ref, disturbances=Disturbances(initial_offset=(0.0, 5.5, 0.0)))  # left edge 6.4 > 6 m
    assert r.status == "boundary" and r.collision.time == 0.0 and len(r.t) == 1


def test_seeded_noise_is_reproducible(make_reference, make_scene):
    ref = make_reference([(0.3, 0.1, 10.0), (-0.3, 0.0, 10.0)])
    scene = make_scene(ref)
    d = Disturbances(accel_noise_std=0.2, steer_rate_noise_std=0.2, initial_offset_std=(0.05, 0.05, 0.02), seed=3)
    a, b = simulate(scene, ref, disturbances=d), simulate(scene, ref, disturbances=d)
    np.testing.assert_array_equal(a.x, b.x)
    c = simulate(scene, ref, disturbances=Disturbances(**{**d.to_dict(), "seed": 4}))
    assert not np.array_equal(a.x[: len(c.x)], c.x[: len(a.x)])
    assert a.status == "reached"


def test_to_dict_is_json_and_in_world_coordinates(make_reference):
    ref = make_reference([(0.3, 0.0, 10.0)], start=(5000.0, 7000.0, 0.0))
    scene = Scene.build(
        name="far", workspace=[[4990, 6990], [5020, 6990], [5020, 7010], [4990, 7010]],
        obstacles=[[[5004.0, 7000.9], [5012.0, 7000.9], [5012.0, 7002.0]]], check=False,  # hit
        start=[5000.0, 7000.0, 0.0], goal=[5003.0, 7000.0, 0.0], vehicle=SEDAN,
    )  # fmt: skip
    local = Trajectory.from_dict(ref.to_dict(), origin=scene.origin)
    r = simulate(scene, local)
    d = json.loads(json.dumps(r.to_dict(origin=scene.origin)))
    assert d["status"] == r.status == "collision"
    assert d["trajectory"]["x"][0] == pytest.approx(5000.0)
    assert d["collision"]["pose"][1] == pytest.approx(7000.0, abs=0.1)
    assert set(d) >= {"success", "final_position_error", "max_lateral_error", "rms_heading_error_deg", "duration"}


def test_diffdrive_is_rejected(make_reference):
    ref = make_reference([(0.3, 0.0, 5.0)])
    scene = Scene.build(
        name="dd", workspace=[[-3, -3], [5, -3], [5, 3], [-3, 3]], obstacles=[],
        start=[0.0, 0.0, 0.0], goal=[1.5, 0.0, 0.0], vehicle=DIFFDRIVE,
    )  # fmt: skip
    with pytest.raises(ParkmindError, match="bicycle"):
        simulate(scene, ref)


def test_a_reference_that_never_moves_is_judged_where_it_stands(make_scene):
    z = np.zeros(3)
    ref = Trajectory(np.arange(3.0), z, z, z, z, z, z, z)
    r = simulate(make_scene(ref), ref)
    assert r.status == "reached" and r.duration == 0.0 and r.segments_total == 0 and len(r.t) == 1


def test_time_limit_is_capped_so_the_work_is_bounded(make_reference, make_scene):
    from parkmind.control.result import MAX_SIMULATED_TIME

    ref = make_reference([(0.3, 0.0, 10.0)])
    r = simulate(make_scene(ref), ref, time_limit=1e9)  # a limit that would allow 2e10 steps
    assert r.status == "reached" and r.time_limit == MAX_SIMULATED_TIME


def test_a_huge_wiggling_reference_ends_as_a_timeout_at_the_cap(make_scene, monkeypatch):
    """2e4 knots of sub-millimetre gear changes (each a stop and start): the run stops at the
    simulated-time cap with status timeout, its knots bounded by the cap (not by the reference)."""
    import parkmind.control.simulator as simulator

    monkeypatch.setattr(simulator, "MAX_SIMULATED_TIME", 20.0)
    n = 20_000
    x = np.concatenate([[0.0], np.cumsum(np.where(np.arange(n - 1) % 3 == 2, -4e-4, 6e-4))])
    z = np.zeros(n)
    ref = Trajectory(t=0.01 * np.arange(n), x=x, y=z, theta=z, v=z, delta=z, a=z, steer_rate=z)
    r = simulate(make_scene(ref), ref)
    assert r.status == "timeout" and not r.success and r.time_limit == 20.0
    assert len(r.t) == round(20.0 / P.dt) + 1 and r.segments_completed < r.segments_total
