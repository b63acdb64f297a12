"""Single-gear Dubins initial guesses: endpoints, kinematic consistency, curvature, unwrapping."""

import math

import numpy as np
import pytest

from parkmind.ocp.guess import dubins_path, knot_guess, path_candidates, speed_profile
from parkmind.scene import Scene, vehicle_preset
from parkmind.scene.pose import wrap_angle

VEH = vehicle_preset("sedan")
R = VEH.min_turning_radius


@pytest.mark.parametrize("direction", [1, -1])
@pytest.mark.parametrize("radius", [R, 1.8 * R])
def test_dubins_path_connects_start_and_anchor_and_is_drivable(direction, radius):
    start, anchor = np.array([1.0, 2.0, 0.3]), np.array([9.0, 6.0, 1.4])
    s, poses, delta = dubins_path(start, anchor, direction, radius, VEH.wheelbase, VEH.max_steer)
    np.testing.assert_allclose(poses[0], start)
    np.testing.assert_allclose(poses[-1, :2], anchor[:2], atol=1e-9)
    assert wrap_angle(poses[-1, 2] - anchor[2]) == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.diff(s) > 0) and np.max(np.diff(s)) < 0.06
    # single gear: the position moves along direction * (cos theta, sin theta)
    d = np.diff(poses[:, :2], axis=0)
    mid = 0.5 * (poses[1:, 2] + poses[:-1, 2])
    along = (d[:, 0] * np.cos(mid) + d[:, 1] * np.sin(mid)) / np.linalg.norm(d, axis=1)
    np.testing.assert_allclose(along, direction, atol=1e-3)
    # curvature within 1 / radius (up to the finite-difference blur at arc joints)
    assert np.max(np.abs(np.diff(poses[:, 2]) / np.diff(s))) <= 1.0 / radius + 1e-6
    assert np.max(np.abs(delta)) <= math.atan(VEH.wheelbase / radius) + 1e-6


def test_reverse_steering_sign_matches_the_bicycle_model():
    # backing up while turning counter-clockwise (theta grows, v < 0) needs delta < 0
    start = np.array([0.0, 0.0, 0.0])
    anchor = np.array([-R, -R, math.pi / 2])  # quarter circle backwards, centre (0, -R)
    s, poses, delta = dubins_path(start, anchor, -1, R, VEH.wheelbase, VEH.max_steer)
    assert s[-1] == pytest.approx(math.pi / 2 * R, rel=1e-3)
    inner = delta[5:-5]
    np.testing.assert_allclose(inner, -VEH.max_steer, atol=1e-6)


def test_headings_are_unwrapped_from_the_start_heading():
    start = np.array([0.0, 0.0, 2 * math.pi + 0.1])  # start heading beyond 2 pi
    anchor = np.array([6.0, 3.0, -3.0])
    _, poses, _ = dubins_path(start, anchor, 1, R, VEH.wheelbase, VEH.max_steer)
    assert poses[0, 2] == start[2]
    assert np.max(np.abs(np.diff(poses[:, 2]))) < 0.05  # continuous
    assert wrap_angle(poses[-1, 2] - anchor[2]) == pytest.approx(0.0, abs=1e-9)


def test_speed_profile_is_the_trapezoid():
    s, v, t = speed_profile(5.0, 0.0, 1.0, 0.5)
    assert t[-1] == pytest.approx(2.0 + 3.0 + 2.0)  # accelerate 1 m, cruise 3 m, brake 1 m
    assert v[0] == 0.0 and v[-1] == pytest.approx(0.0, abs=1e-12) and v.max() == pytest.approx(1.0)
    _, v, t = speed_profile(0.5, 0.0, 1.0, 0.5)  # too short to reach cruise speed: triangle
    assert t[-1] == pytest.approx(2.0 * math.sqrt(0.5 / 0.5)) and v.max() < 1.0


def _scene():
    return Scene.build(
        name="guess", workspace=[[0, 0], [24, 0], [24, 12], [0, 12]],
        obstacles=[[[9, 0], [13, 0], [13, 4.5], [9, 4.5]]], start=[3, 7, 0], goal=[20, 7, 0], vehicle=VEH,
    )


def test_candidates_are_sorted_by_collision_then_length():
    scene = _scene()
    cands = path_candidates(scene, np.array([3.0, 7.0, 0.0]), np.array([11.0, 8.5, 0.0]), 1)
    dubins = [c for c in cands if c.kind == "dubins"]
    assert [c.radius for c in sorted(dubins, key=lambda c: c.radius)] == pytest.approx([R, 1.3 * R, 1.8 * R])
    assert [c.kind for c in cands].count("hermite") == 1
    keys = [(round(c.collision, 6), c.length) for c in cands]
    assert keys == sorted(keys)
    assert cands[0].collision == 0.0


@pytest.mark.parametrize("direction", [1, -1])
def test_knot_guess_starts_at_x_init_and_stops_at_the_anchor(direction):
    scene = _scene()
    x_init = np.array([3.0, 7.0, 0.0, 0.0, 0.1])
    anchor = np.array([11.0, 8.5, 0.2]) if direction > 0 else np.array([1.9, 8.0, -0.3])
    (cand, *_) = path_candidates(scene, x_init[:3], anchor, direction)
    k = knot_guess(cand, 30, x_init, VEH, 1.0, 0.5)
    assert k.X.shape == (31, 5) and k.U.shape == (30, 2)
    np.testing.assert_array_equal(k.X[0], x_init)
    np.testing.assert_allclose(k.X[-1, :2], anchor[:2], atol=1e-9)
    assert k.X[-1, 3] == 0.0
    assert np.all(direction * k.X[:, 3] >= 0.0)
    assert k.T >= cand.length / 1.0  # never faster than the cruise speed
    assert np.all(np.abs(k.U[:, 0]) <= VEH.max_accel) and np.all(np.abs(k.U[:, 1]) <= VEH.max_steer_rate)


@pytest.mark.parametrize("direction", [1, -1])
def test_hermite_candidate_joins_the_poses_in_the_direction_of_travel(direction):
    """A short move with a heading change: the Hermite guess stays near the two poses, while the
    shortest Dubins path loops (a multi-point-turn step)."""
    from parkmind.ocp.guess import hermite_path

    start, anchor = np.array([0.0, 0.0, 0.0]), np.array([1.5 * direction, 0.3, 0.25])
    s, poses, delta = hermite_path(start, anchor, direction, VEH.wheelbase, VEH.max_steer)
    np.testing.assert_allclose(poses[0], start, atol=1e-12)
    np.testing.assert_allclose(poses[-1], anchor, atol=1e-12)
    assert s[-1] < 2.0  # no loop
    # the heading follows the travel direction: forward moves along +heading, reverse along -heading
    step = np.diff(poses[:, :2], axis=0)
    along = step[:, 0] * np.cos(poses[:-1, 2]) + step[:, 1] * np.sin(poses[:-1, 2])
    assert np.all(direction * along > -1e-9)
    assert np.all(np.abs(delta) <= VEH.max_steer + 1e-12)
    loop = [c for c in path_candidates(_scene_empty(), start, anchor, direction) if c.kind == "dubins"]
    assert min(c.length for c in loop) > 5.0


def _scene_empty():
    from parkmind.scene.scene import Scene

    return Scene.build(name="empty", workspace=[[-20, -20], [20, -20], [20, 20], [-20, 20]], obstacles=[],
                       start=[0, 0, 0], goal=[5, 0, 0], vehicle=VEH)
