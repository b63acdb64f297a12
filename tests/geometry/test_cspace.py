"""C_free membership, translational C-obstacles and the clearance radius rho (eq. 3)."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import Point

from parkmind.geometry.clearance import clearances
from parkmind.geometry.cspace import (
    clearance_radius,
    in_cfree,
    in_cfree_many,
    minkowski_sum,
    obstacle_cobstacle,
    translational_cobstacle,
    workspace_free_positions,
)
from parkmind.geometry.footprint import footprint, footprints
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset

SEDAN = vehicle_preset("sedan")
BIG = [[-30, -30], [40, -30], [40, 40], [-30, 40]]
L_SHAPE = [[0, 0], [4, 0], [4, 1], [1, 1], [1, 4], [0, 4]]
# a closed ring with a 1 m slot on the right: cavity x in [1, 9], y in [1, 5]
C_SHAPE = [[0, 0], [10, 0], [10, 2.5], [9, 2.5], [9, 1], [1, 1], [1, 5], [9, 5], [9, 3.5], [10, 3.5], [10, 6], [0, 6]]


def make_scene(obstacles, workspace=BIG, vehicle=SEDAN):
    return Scene.build(
        name="t", workspace=workspace, obstacles=obstacles, start=[0, 0, 0], goal=[0, 0, 0],
        vehicle=vehicle, check=False,
    )


def box(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


# -- membership ------------------------------------------------------------------------------------
def test_touching_obstacle_is_collision_touching_boundary_is_not():
    scene = make_scene([box(-5, 2.7, 10, 4)], workspace=box(-0.9, -5, 20, 10))
    # left side of the car exactly on the obstacle face y = 2.7
    assert not in_cfree(scene, (0.0, 2.7 - 0.925, 0.0))
    assert scene.pose_violations(Pose(0.0, 2.7 - 0.925, 0.0))
    assert in_cfree(scene, (0.0, 2.7 - 0.925 - 1e-6, 0.0))
    # rear bumper exactly on the workspace edge x = -0.9
    assert in_cfree(scene, Pose(0.0, 0.0, 0.0)) and not scene.pose_violations(Pose(0.0, 0.0, 0.0))
    assert not in_cfree(scene, (-1e-6, 0.0, 0.0))


def test_in_cfree_many_agrees_with_pose_violations():
    obstacles = [L_SHAPE, box(6, 2, 8, 3.5), [[9, 6], [12, 6.5], [10, 9]], C_SHAPE]
    obstacles[3] = [[x + 14, y + 4] for x, y in C_SHAPE]
    scene = make_scene(obstacles, workspace=[[-3, -3], [26, -3], [26, 12], [12, 12], [12, 20], [-3, 20]])
    rng = np.random.default_rng(5)
    poses = np.c_[rng.uniform([-4, -4], [27, 21], (400, 2)), rng.uniform(-math.pi, math.pi, 400)]
    # plus poses touching the box obstacle exactly and touching the workspace edge
    poses = np.vstack([poses, [[6 - 3.6, 2.5, 0.0], [-3 + 0.9, 5.0, 0.0], [-2.0, 5.0, math.pi / 2]]])
    got = in_cfree_many(scene, poses)
    expected = np.array([not scene.pose_violations(Pose(*p)) for p in poses])
    np.testing.assert_array_equal(got, expected)
    assert 50 < got.sum() < len(poses) - 50
    assert all(in_cfree(scene, p) == e for p, e in zip(poses[:60], expected[:60]))


# -- C-obstacles -----------------------------------------------------------------------------------
def test_cobstacle_of_box_at_heading_zero_is_grown_box():
    # O (+) -F for F = [-0.9, 3.6] x [-0.925, 0.925]: x grows by 3.6 on the left and 0.9 on the right
    co = obstacle_cobstacle(shapely.box(2, 1, 4, 3), SEDAN, 0.0)
    expected = shapely.box(2 - 3.6, 1 - 0.925, 4 + 0.9, 3 + 0.925)
    assert co.symmetric_difference(expected).area < 1e-12


def test_minkowski_sum_nonconvex_matches_union_of_translates():
    # L (+) square: the union of the L translated to the square's corners plus the edge sweeps
    L = shapely.Polygon(L_SHAPE)
    sq = np.array([[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5]])
    got = minkowski_sum(L, sq)
    arms = shapely.union_all([shapely.box(0, 0, 4.5, 1.5), shapely.box(0, 0, 1.5, 4.5)])
    assert got.symmetric_difference(arms).area < 1e-12


def test_cobstacle_with_hole_and_radius_inside_cavity():
    # the car fits in the C's cavity at heading 0: CO has a hole of reference positions
    scene = make_scene([C_SHAPE])
    co = obstacle_cobstacle(scene.obstacles[0], SEDAN, 0.0)
    assert len(co.interiors) == 1
    hole = shapely.Polygon(co.interiors[0])
    assert hole.symmetric_difference(shapely.box(1 + 0.9, 1 + 0.925, 9 - 3.6, 5 - 0.925)).area < 1e-12
    centre = (3.65, 3.0, 0.0)  # 1.075 m from the hole's top/bottom, 1.75 m from its ends
    assert in_cfree(scene, centre)
    assert clearance_radius(scene, centre, rho_cap=1.0) == pytest.approx(1.0)
    assert clearance_radius(scene, centre, rho_cap=2.0) == pytest.approx(1.075, abs=1e-12)
    # turned by 90 deg the car does not fit: the pose is in collision
    assert clearance_radius(scene, (3.65, 3.0, math.pi / 2)) == 0.0


@pytest.mark.parametrize("theta", [0.0, 0.7, -2.2])
def test_cobstacle_membership_equals_footprint_collision(theta):
    ws = [[-3, -3], [30, -3], [30, 10], [12, 10], [12, 22], [-3, 22]]
    scene = make_scene([L_SHAPE, [[x + 14, y] for x, y in C_SHAPE], [[4, 12], [6, 13], [4.5, 15]]], workspace=ws)
    co = translational_cobstacle(scene, theta)
    rng = np.random.default_rng(int(1000 * abs(theta)))
    q = rng.uniform([-5, -5], [32, 24], (3000, 2))
    inside_co = shapely.contains_xy(co, q[:, 0], q[:, 1])
    collide = ~in_cfree_many(scene, np.c_[q, np.full(len(q), theta)])
    near = shapely.distance(shapely.points(q), co.boundary) < 1e-9
    np.testing.assert_array_equal(inside_co[~near], collide[~near])
    assert 300 < collide.sum() < 2850


def test_region_restriction_is_exact():
    scene = make_scene([L_SHAPE, box(6, 2, 8, 3.5)], workspace=[[-3, -3], [20, -3], [20, 6], [8, 6], [8, 14], [-3, 14]])
    region = shapely.box(2, 1, 6, 5)
    full = translational_cobstacle(scene, 0.4)
    part = translational_cobstacle(scene, 0.4, region)
    assert part.symmetric_difference(full.intersection(region)).area < 1e-9
    free = workspace_free_positions(scene, 0.4, region)
    assert free.symmetric_difference(workspace_free_positions(scene, 0.4).intersection(region)).area < 1e-9


# -- clearance radius ---------------------------------------------------------------------------------
def test_clearance_radius_hand_cases():
    scene = make_scene([box(-5, 3, 15, 4)], workspace=box(-10, -10, 20, 10))
    assert clearance_radius(scene, (2.0, 2.7 - 0.925, 0.0)) == pytest.approx(0.3, abs=1e-12)
    assert clearance_radius(scene, (2.0, 2.7 - 0.925, 0.0), rho_cap=0.25) == pytest.approx(0.25)
    assert clearance_radius(scene, (2.0, -3.0, 0.0)) == pytest.approx(1.0)  # open space: the cap
    assert clearance_radius(scene, (2.0, 2.5, 0.0)) == 0.0  # overlapping the wall
    assert clearance_radius(scene, (-9.1, -3.0, 0.0)) == 0.0  # rear bumper on the boundary
    assert clearance_radius(scene, (-8.6, -3.0, 0.0)) == pytest.approx(0.5, abs=1e-12)
    assert clearance_radius(scene, (2.0, -3.0, 0.0), rho_cap=0.0) == 0.0
    with pytest.raises(ValueError, match="rho_cap"):
        clearance_radius(scene, (2.0, -3.0, 0.0), rho_cap=-1.0)


def test_clearance_radius_equals_clipped_clearance():
    # two independent computations: C-obstacle distance vs footprint-obstacle distances
    scene = make_scene([L_SHAPE, box(6, 2, 8, 3.5), [[9, 6], [12, 6.5], [10, 9]]], workspace=box(-3, -3, 15, 12))
    rng = np.random.default_rng(2)
    poses = np.c_[rng.uniform([-3, -3], [15, 12], (120, 2)), rng.uniform(-math.pi, math.pi, 120)]
    s = clearances(scene, poses)
    for p, sk in zip(poses, s):
        assert clearance_radius(scene, p, rho_cap=1.5) == pytest.approx(min(max(sk, 0.0), 1.5), abs=1e-9)
    assert (s > 0).sum() > 20


# -- rho against brute force (hypothesis) -----------------------------------------------------------
def brute_rho(scene, pose, cap, n_dir=240, n_step=50, n_bisect=30, refine=8, n_sub=40):
    """Min over n_dir rays of the first collision along the ray (dense steps, then bisection),
    using only shapely predicates on footprints; then the ``refine`` best rays are re-sampled
    with ``n_sub`` rays each across one direction spacing either side (a nearest C-obstacle
    *vertex* between two coarse rays is otherwise seen only through its adjacent edges)."""
    v, W, obs = scene.vehicle, scene.workspace, scene.obstacles
    theta = pose[2]

    def free(points):
        fps = footprints(v, np.c_[points, np.full(len(points), theta)])
        ok = shapely.contains(W, fps)
        for o in obs:
            ok &= ~shapely.intersects(fps, o)
        return ok

    q = np.asarray(pose[:2], dtype=float)
    if not free(q[None])[0]:
        return 0.0
    ts = np.linspace(0, cap, n_step + 1)[1:]

    def first_hits(ang):
        u = np.c_[np.cos(ang), np.sin(ang)]
        ok = free((q + ts[None, :, None] * u[:, None, :]).reshape(-1, 2)).reshape(len(ang), n_step)
        out = np.full(len(ang), cap)
        hit = ~ok.all(axis=1)
        if not hit.any():
            return out
        k = np.argmin(ok[hit], axis=1)  # first colliding step
        hi = ts[k]
        lo = np.where(k > 0, ts[np.maximum(k - 1, 0)], 0.0)
        uh = u[hit]
        for _ in range(n_bisect):
            mid = 0.5 * (lo + hi)
            fm = free(q + mid[:, None] * uh)
            lo, hi = np.where(fm, mid, lo), np.where(fm, hi, mid)
        out[hit] = lo
        return out

    ang = np.linspace(0, 2 * np.pi, n_dir, endpoint=False)
    dist = first_hits(ang)
    if dist.min() >= cap:
        return cap
    step = 2 * np.pi / n_dir
    best = ang[np.argsort(dist, kind="stable")[:refine]]
    fine = (best[:, None] + np.linspace(-step, step, n_sub)[None, :]).ravel()
    return float(min(cap, dist.min(), first_hits(fine).min()))


@st.composite
def random_scene(draw):
    vehicle = vehicle_preset(draw(st.sampled_from(["sedan", "diffdrive"])))
    scale = 1.0 if vehicle.name == "sedan" else 0.25
    theta = draw(st.floats(-math.pi, math.pi))
    pose = np.array([0.0, 0.0, theta])
    fp = footprint(vehicle, pose)
    R = vehicle.circumradius
    margins = [draw(st.floats(0.1, 2.0)) * scale + R for _ in range(4)]
    ws = box(-margins[0], -margins[1], margins[2], margins[3])
    obstacles = []
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["rect", "tri", "L"]))
        w, h = (draw(st.floats(0.3, 2.5)) * scale for _ in range(2))
        base = {
            "rect": box(0, 0, w, h),
            "tri": [[0, 0], [w, 0], [draw(st.floats(0.0, 1.0)) * w, h]],
            "L": [[0, 0], [w, 0], [w, 0.4 * h], [0.4 * w, 0.4 * h], [0.4 * w, h], [0, h]],
        }[kind]
        poly = affinity.rotate(shapely.Polygon(base), draw(st.floats(-math.pi, math.pi)), use_radians=True)
        poly = affinity.translate(poly, -poly.centroid.x, -poly.centroid.y)
        phi = draw(st.floats(-math.pi, math.pi))
        gap = draw(st.floats(-0.15, 1.2)) * scale
        u = np.array([math.cos(phi), math.sin(phi)])
        c = np.array([fp.centroid.x, fp.centroid.y])
        poly = affinity.translate(poly, *(c + 10 * u))
        for _ in range(8):  # slide towards the car until the gap is max(gap, 0) (1-Lipschitz: never overshoots)
            step = poly.distance(fp) - max(gap, 0.0)
            poly = affinity.translate(poly, *(-step * u))
        if gap < 0:
            poly = affinity.translate(poly, *(gap * u))
        obstacles.append([list(xy) for xy in poly.exterior.coords[:-1]])
    cap = draw(st.sampled_from([0.5, 1.0])) * (1.0 if scale == 1.0 else 0.5)
    return make_scene(obstacles, workspace=ws, vehicle=vehicle), pose, cap


@settings(max_examples=30, deadline=None)
@given(random_scene())
def test_rho_matches_brute_force(case):
    scene, pose, cap = case
    exact = clearance_radius(scene, pose, rho_cap=cap)
    brute = brute_rho(scene, pose, cap)
    assert 0.0 <= exact <= cap
    # brute force over a subset of directions can only over-estimate; it is fine to 0.5 % of the cap
    assert exact <= brute + 1e-6
    assert exact >= brute - 0.005 * cap
    if exact == 0.0:
        assert not in_cfree(scene, pose) or brute < 1e-6
    # the disc of radius rho is really free (up to the sampling of its circle)
    if exact > 1e-6:
        ang = np.linspace(0, 2 * np.pi, 73)
        ring = pose[:2] + 0.999 * exact * np.c_[np.cos(ang), np.sin(ang)]
        assert in_cfree_many(scene, np.c_[ring, np.full(len(ring), pose[2])]).all()
    assert Point(0, 0).within(scene.workspace)
