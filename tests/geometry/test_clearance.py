"""Signed full-footprint clearance: hand-computed cases, batched vs single, exactness of depths."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity

from parkmind.geometry.clearance import (
    Clearance,
    boundary_penetration,
    clearance_matrix,
    clearances,
    obstacle_penetration,
    signed_clearance,
)
from parkmind.geometry.cspace import in_cfree_many
from parkmind.geometry.footprint import footprint
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset

SEDAN = vehicle_preset("sedan")  # reference point 0.90 ahead of the rear bumper, 3.60 behind the front
BIG = [[-30, -30], [40, -30], [40, 40], [-30, 40]]
L_SHAPE = [[0, 0], [4, 0], [4, 1], [1, 1], [1, 4], [0, 4]]  # nonconvex, reflex vertex at (1, 1)


def make_scene(obstacles, workspace=BIG, vehicle=SEDAN):
    return Scene.build(
        name="t", workspace=workspace, obstacles=obstacles, start=[0, 0, 0], goal=[0, 0, 0],
        vehicle=vehicle, check=False,
    )


def box(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def rotate(points, angle):
    c, s = math.cos(angle), math.sin(angle)
    return [[c * x - s * y, s * x + c * y] for x, y in points]


# -- hand-computed cases ----------------------------------------------------------------------------
@pytest.mark.parametrize("alpha", [0.0, 0.4, math.pi / 2, -2.5])
def test_parallel_to_wall_known_gap(alpha):
    # car along +x, its left side at y = 2.7; wall face at y = 3 -> gap 0.3. Whole set-up rotated by alpha.
    wall = rotate(box(-5, 3, 15, 4), alpha)
    (x, y), = rotate([[2.0, 2.7 - 0.925]], alpha)
    scene = make_scene([wall])
    c = signed_clearance(scene, (x, y, alpha))
    assert isinstance(c, Clearance)
    assert (c.kind, c.index) == ("obstacle", 0)
    assert c.value == pytest.approx(0.3, abs=1e-9)
    # witness points: on the car's left side and on the wall face, 0.3 apart along the wall normal
    back = np.array(rotate([list(c.point_on_vehicle), list(c.point_on_environment)], -alpha))
    assert back[0, 1] == pytest.approx(2.7, abs=1e-9) and back[1, 1] == pytest.approx(3.0, abs=1e-9)
    assert -0.9 + 2.0 - 1e-9 <= back[0, 0] <= 3.6 + 2.0 + 1e-9
    assert np.linalg.norm(c.point_on_vehicle - c.point_on_environment) == pytest.approx(0.3, abs=1e-9)


def test_corner_to_corner_distance():
    # front-left corner (3.6, 0.925); box corner at (3.9, 1.325): a 3-4-5 triangle scaled by 0.1
    scene = make_scene([box(3.9, 1.325, 5, 3)])
    c = signed_clearance(scene, (0.0, 0.0, 0.0))
    assert c.value == pytest.approx(0.5, abs=1e-12)
    np.testing.assert_allclose(c.point_on_vehicle, [3.6, 0.925], atol=1e-12)
    np.testing.assert_allclose(c.point_on_environment, [3.9, 1.325], atol=1e-12)


def test_penetration_front_into_box():
    # box covers the full car width from x = 3.4: the front sticks 0.2 m in; escape = 0.2 m backwards
    scene = make_scene([box(3.4, -3, 6, 3)])
    c = signed_clearance(scene, (0.0, 0.0, 0.0))
    assert (c.kind, c.index) == ("obstacle", 0)
    assert c.value == pytest.approx(-0.2, abs=1e-12)
    np.testing.assert_allclose(c.escape_translation, [-0.2, 0.0], atol=1e-12)
    assert c.point_on_vehicle[0] == pytest.approx(3.6, abs=1e-12)
    assert c.point_on_environment[0] == pytest.approx(3.4, abs=1e-12)


def test_penetration_corner_overlap():
    # corner overlap 0.10 (x) by 0.15 (y): cheapest escape is 0.10 backwards
    scene = make_scene([box(3.5, 0.775, 6, 3)])
    c = signed_clearance(scene, (0.0, 0.0, 0.0))
    assert c.value == pytest.approx(-0.1, abs=1e-12)
    np.testing.assert_allclose(c.escape_translation, [-0.1, 0.0], atol=1e-12)


def test_penetration_rotated_car_into_wall():
    # at 45 deg the front-left corner is at height sqrt(.5) * (3.6 + 0.925); wall from y = 3
    scene = make_scene([box(-20, 3, 20, 10)])
    c = signed_clearance(scene, (0.0, 0.0, math.pi / 4))
    depth = math.sqrt(0.5) * 4.525 - 3.0
    assert c.value == pytest.approx(-depth, abs=1e-12)
    np.testing.assert_allclose(c.escape_translation, [0.0, -depth], atol=1e-12)


def test_boundary_clearance_inside_rectangle():
    scene = make_scene([], workspace=box(0, 0, 20, 10))  # edges: 0 bottom, 1 right, 2 top, 3 left
    c = signed_clearance(scene, (5.0, 4.0, 0.0))  # gaps: bottom 3.075, top 5.075, rear 4.1, front 11.4
    assert (c.kind, c.index) == ("boundary", 0)
    assert c.value == pytest.approx(3.075, abs=1e-12)
    assert c.point_on_vehicle[1] == pytest.approx(3.075) and c.point_on_environment[1] == pytest.approx(0.0)
    c = signed_clearance(scene, (10.0, 1.5, math.pi / 2))  # rear bumper at y = 0.6
    assert (c.kind, c.index, c.value) == ("boundary", 0, pytest.approx(0.6, abs=1e-12))
    np.testing.assert_allclose(clearance_matrix(scene, [(5.0, 4.0, 0.0)]), [[3.075]], atol=1e-12)


def test_boundary_penetration_rectangle():
    scene = make_scene([], workspace=box(0, 0, 20, 10))
    c = signed_clearance(scene, (0.6, 5.0, 0.0))  # rear bumper at x = -0.3
    assert (c.kind, c.index) == ("boundary", 3)
    assert c.value == pytest.approx(-0.3, abs=1e-12)
    np.testing.assert_allclose(c.escape_translation, [0.3, 0.0], atol=1e-12)
    # at 45 deg both rear corners stick out by sqrt(.5)*1.825 - 1, one down and one left: escape diagonally
    out = math.sqrt(0.5) * 1.825 - 1.0
    c = signed_clearance(scene, (1.0, 1.0, math.pi / 4))
    assert c.value == pytest.approx(-out * math.sqrt(2), abs=1e-9)
    np.testing.assert_allclose(c.escape_translation, [out, out], atol=1e-9)
    assert boundary_penetration(scene, (1.0, 1.0, math.pi / 4)) == pytest.approx(out * math.sqrt(2), abs=1e-9)
    assert clearances(scene, [(1.0, 1.0, math.pi / 4)])[0] == pytest.approx(-out * math.sqrt(2), abs=1e-9)


def test_nonconvex_l_obstacle_gap_and_penetration():
    scene = make_scene([L_SHAPE])
    # inside the concave corner: rear bumper 0.3 right of the vertical arm, left side 0.6 above the horizontal arm
    c = signed_clearance(scene, (1.3 + 0.9, 1.6 + 0.925, 0.0))
    assert (c.kind, c.index) == ("obstacle", 0)
    assert c.value == pytest.approx(0.3, abs=1e-12)
    # 0.2 into the vertical arm and 0.3 into the horizontal arm: only the diagonal (0.2, 0.3) frees both
    pose = (0.8 + 0.9, 0.7 + 0.925, 0.0)
    c = signed_clearance(scene, pose)
    assert c.value == pytest.approx(-math.hypot(0.2, 0.3), abs=1e-12)
    np.testing.assert_allclose(c.escape_translation, [0.2, 0.3], atol=1e-12)
    np.testing.assert_allclose(c.point_on_environment, [1.0, 1.0], atol=1e-12)  # the reflex vertex
    assert obstacle_penetration(scene, pose, 0) == pytest.approx(math.hypot(0.2, 0.3), abs=1e-12)
    # the convex hull of the L would wrongly report a much deeper penetration
    assert clearance_matrix(scene, [pose])[0, 0] == pytest.approx(-math.hypot(0.2, 0.3), abs=1e-12)


def test_nonconvex_workspace():
    # L-shaped W: the region x > 6, y > 6 is outside
    ws = [[0, 0], [20, 0], [20, 6], [6, 6], [6, 20], [0, 20]]
    scene = make_scene([], workspace=ws)
    # car in the vertical arm with its front 1.6 m past x = 6 (above y = 6): escape 1.6 m backwards
    c = signed_clearance(scene, (4.0, 7.0, 0.0))
    assert c.kind == "boundary"
    assert c.value == pytest.approx(-1.6, abs=1e-12)
    np.testing.assert_allclose(c.escape_translation, [-1.6, 0.0], atol=1e-12)
    assert c.index == 3  # the edge (6, 6)-(6, 20)
    # inside, near the reflex vertex (6, 6): front-left corner (5.6, 5.5)
    c = signed_clearance(scene, (2.0, 4.575, 0.0))
    assert c.value == pytest.approx(math.hypot(0.4, 0.5), abs=1e-12)
    np.testing.assert_allclose(c.point_on_environment, [6.0, 6.0], atol=1e-12)


def test_vehicle_fits_nowhere_is_minus_infinity():
    scene = make_scene([], workspace=box(0, 0, 3, 3))  # 4.5 m car in a 3 m square
    c = signed_clearance(scene, (1.0, 1.5, 0.0))
    assert c.kind == "boundary" and c.value == -math.inf and c.index == -1
    assert np.all(np.isnan(c.point_on_vehicle))
    assert clearances(scene, [(1.0, 1.5, 0.0)])[0] == -math.inf


# -- batched vs single ----------------------------------------------------------------------------
def random_poses(rng, n, lo=(-4, -4), hi=(14, 12)):
    return np.c_[rng.uniform(lo, hi, (n, 2)), rng.uniform(-math.pi, math.pi, n)]


MIXED = [
    L_SHAPE,
    box(6, 2, 8, 3.5),
    [[9, 6], [12, 6.5], [10, 9]],
    [[2, 7], [5, 7], [5, 10], [4, 10], [4, 8], [3, 8], [3, 10], [2, 10]],  # U shape
]


def test_batched_agrees_with_single_pose():
    scene = make_scene(MIXED, workspace=box(-3, -3, 15, 12))
    poses = random_poses(np.random.default_rng(7), 150)
    mat = clearance_matrix(scene, poses)
    assert mat.shape == (150, len(MIXED) + 1)
    np.testing.assert_allclose(clearances(scene, poses), mat.min(axis=1))
    n_collide = 0
    for k, p in enumerate(poses):
        c = signed_clearance(scene, p)
        assert c.value == pytest.approx(mat[k].min(), abs=1e-9)
        col = c.index if c.kind == "obstacle" else len(MIXED)
        assert mat[k, col] == pytest.approx(c.value, abs=1e-9)
        fp = footprint(SEDAN, p)
        for j, o in enumerate(scene.obstacles):  # every column against its single-pair definition
            if fp.intersects(o):
                n_collide += 1
                assert mat[k, j] <= 0.0
                assert -mat[k, j] == pytest.approx(obstacle_penetration(scene, p, j), abs=1e-9)
            else:
                assert mat[k, j] == pytest.approx(fp.distance(o), abs=1e-12) and mat[k, j] > 0
        if scene.workspace.contains(fp):
            assert mat[k, -1] == pytest.approx(fp.distance(scene.workspace.exterior), abs=1e-12)
        else:
            assert -mat[k, -1] == pytest.approx(boundary_penetration(scene, p), abs=1e-9) and mat[k, -1] < 0
    assert n_collide > 10  # the sample exercises the penetration branches


def test_sign_consistent_with_cfree():
    scene = make_scene(MIXED, workspace=box(-3, -3, 15, 12))
    poses = random_poses(np.random.default_rng(11), 300)
    mat = clearance_matrix(scene, poses)
    free = np.all(mat[:, :-1] > 0, axis=1) & (mat[:, -1] >= 0)
    np.testing.assert_array_equal(free, in_cfree_many(scene, poses))


def test_no_obstacles_and_empty_batch():
    scene = make_scene([], workspace=box(0, 0, 20, 10))
    assert clearance_matrix(scene, np.zeros((0, 3))).shape == (0, 1)
    assert clearance_matrix(scene, [(5, 5, 0)]).shape == (1, 1)


def test_lipschitz_across_contact():
    # sliding through an obstacle, the signed clearance changes by at most the step (1-Lipschitz)
    scene = make_scene([L_SHAPE, box(6, 2, 8, 3.5)])
    xs = np.linspace(-6, 12, 901)
    poses = np.c_[xs, np.full_like(xs, 2.3), np.full_like(xs, 0.3)]
    s = clearance_matrix(scene, poses)[:, :2]
    assert np.all(np.abs(np.diff(s, axis=0)) <= np.diff(xs)[0] + 1e-9)
    assert s.min() < -0.5 and s.max() > 1.0


# -- exactness of the penetration depth (hypothesis) ------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(
    cx=st.floats(-1.0, 5.0),
    cy=st.floats(-1.5, 1.5),
    w=st.floats(0.3, 3.0),
    h=st.floats(0.3, 3.0),
    rot=st.floats(-math.pi, math.pi),
    theta=st.floats(-math.pi, math.pi),
    shape=st.sampled_from(["box", "triangle", "L"]),
)
def test_depth_is_minimal_and_sufficient(cx, cy, w, h, rot, theta, shape):
    base = {
        "box": box(0, 0, w, h),
        "triangle": [[0, 0], [w, 0], [0.3 * w, h]],
        "L": [[0, 0], [w, 0], [w, 0.3 * h], [0.3 * w, 0.3 * h], [0.3 * w, h], [0, h]],
    }[shape]
    poly = affinity.translate(affinity.rotate(shapely.Polygon(base), rot, use_radians=True), cx, cy)
    scene = make_scene([list(poly.exterior.coords)[:-1]])
    pose = np.array([0.0, 0.0, theta])
    c = signed_clearance(scene, pose)
    fp = footprint(SEDAN, pose)
    obstacle = scene.obstacles[0]
    if not fp.intersects(obstacle):
        assert c.value == pytest.approx(fp.distance(obstacle), abs=1e-12)
        return
    depth = -c.value
    assert depth >= 0 and c.kind == "obstacle"
    d = c.escape_translation
    assert np.linalg.norm(d) == pytest.approx(depth, abs=1e-9)
    # sufficient: just beyond the escape translation the pair is apart
    beyond = d * (1 + 1e-6) + 1e-9 * np.sign(d)
    moved = footprint(SEDAN, (beyond[0], beyond[1], theta))
    assert not moved.intersects(obstacle) or moved.distance(obstacle) < 1e-7
    # minimal: every translation shorter than the depth still collides
    if depth > 1e-6:
        ang = np.linspace(0, 2 * np.pi, 97)[:-1]
        r = depth * (1 - 1e-6)
        polys = [footprint(SEDAN, (r * math.cos(a), r * math.sin(a), theta)) for a in ang]
        assert np.all(shapely.intersects(np.array(polys), obstacle))
    # batched (separating axes for convex shapes) agrees
    assert clearance_matrix(scene, [pose])[0, 0] == pytest.approx(c.value, abs=1e-9)


def test_convex_depth_with_a_repeated_vertex_is_finite():
    """A zero-length edge (repeated vertex) has no normal: no nan, no RuntimeWarning."""
    import warnings

    import numpy as np

    from parkmind.geometry import clearance

    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    corners = np.array([[[0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6]]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        depth = clearance._convex_depths(corners, square)
    assert np.all(np.isfinite(depth)) and depth[0] > 0.0
