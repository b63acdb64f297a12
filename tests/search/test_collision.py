"""The search's clearance bounds against exact shapely geometry, and the sweep rule."""

import math

import numpy as np
import pytest
import shapely

from parkmind.geometry.footprint import footprints
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset
from parkmind.search.collision import SegmentChecker, motions_ok
from parkmind.search.pieces import advance


@pytest.fixture(scope="module")
def scene():
    # nonconvex workspace (a notch), a nonconvex obstacle, a small triangle and a thin wall
    return Scene.build(
        name="collision-test",
        workspace=[[0, 0], [20, 0], [20, 12], [12, 12], [12, 9], [8, 9], [8, 12], [0, 12]],
        obstacles=[
            [[3, 2], [6, 2], [6, 3], [4, 3], [4, 5], [3, 5]],
            [[14, 6], [15, 5.5], [15.5, 6.8]],
            [[10, 1], [10.1, 1], [10.1, 5], [10, 5]],
        ],
        start=[1.5, 8.0, 0.0],
        goal=[16.0, 2.0, 0.0],
        vehicle=vehicle_preset("sedan"),
    )


def exact_distances(scene, poses):
    """Clearance of each footprint (0 if it leaves W or touches an obstacle)."""
    fps = footprints(scene.vehicle, poses)
    inside = shapely.contains(scene.workspace, fps)
    d = shapely.distance(fps, scene.workspace.boundary)
    d = np.minimum(d, shapely.distance(fps, scene.obstacle_union))
    return np.where(inside & ~shapely.intersects(fps, scene.obstacle_union), d, 0.0)


def random_poses(n, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-1, 21, n), rng.uniform(-1, 13, n), rng.uniform(-math.pi, math.pi, n)])


def test_lower_bound_is_exact_below_the_cap_and_never_optimistic(scene):
    checker = SegmentChecker(scene, cap=0.6)
    poses = random_poses(4000, 1)
    lb = checker.lower_bounds(poses)
    exact = exact_distances(scene, poses)
    free = exact > 0.0
    # never optimistic, and exact (rectangle-segment distances) whenever it matters
    assert np.all(lb[free] <= exact[free] + 1e-9)
    near = free & (exact < 0.6)
    assert near.sum() > 100
    assert np.allclose(lb[near], exact[near], atol=1e-9)
    assert np.all(lb[free & (exact >= 0.6)] == pytest.approx(0.6))
    # colliding poses: the footprint meets an edge, so lb <= 0 (deep inside an obstacle excluded:
    # the search only reaches poses continuously from a free start)
    fps = footprints(scene.vehicle, poses)
    meets_edge = shapely.intersects(fps, shapely.union_all([scene.workspace.boundary, scene.obstacle_union.boundary]))
    assert np.all(lb[meets_edge] <= 0.0)
    assert np.all(lb[~meets_edge & free] > 0.0)


def test_bucket_selection_matches_all_segments(scene):
    checker = SegmentChecker(scene, reach=1.0, cap=0.5)
    rng = np.random.default_rng(2)
    for _ in range(200):
        base = np.array([rng.uniform(0, 20), rng.uniform(0, 12), rng.uniform(-math.pi, math.pi)])
        near = checker.near(base[0], base[1])
        ang = rng.uniform(0, 2 * math.pi, 20)
        r = rng.uniform(0, 1.0, 20)
        poses = np.column_stack([base[0] + r * np.cos(ang), base[1] + r * np.sin(ang), rng.uniform(-3, 3, 20)])
        assert np.allclose(checker.lower_bounds(poses, near), checker.lower_bounds(poses))


def test_accepted_motions_are_collision_free_by_a_dense_exact_check(scene):
    """Random arcs: whatever the sweep rule accepts has clearance >= the margin on a 1 mm sweep."""
    checker = SegmentChecker(scene, reach=1.0, cap=0.3)
    rng = np.random.default_rng(5)
    margin, n = 0.02, 10
    accepted = rejected = 0
    for _ in range(300):
        start = np.array([rng.uniform(1, 19), rng.uniform(1, 11), rng.uniform(-math.pi, math.pi)])
        c0 = exact_distances(scene, start[None])[0]
        if c0 <= margin:
            continue
        kappa = rng.uniform(-0.2, 0.2, 6)
        sigma = rng.choice([-1.0, 1.0], 6)
        samples = advance(start, sigma[:, None] * np.arange(1, n + 1)[None, :] / n, kappa[:, None])
        lb = checker.lower_bounds(samples.reshape(-1, 3)).reshape(6, n)
        ok = motions_ok(checker, None, start, c0 - margin, samples, lb - margin, sigma / n, kappa, margin)
        for m in range(6):
            dense = advance(start, sigma[m] * np.linspace(0, 1, 1001), kappa[m])
            if ok[m]:
                accepted += 1
                assert exact_distances(scene, dense).min() >= margin - 1e-9
            else:
                rejected += 1
    assert accepted > 100 and rejected > 50  # both branches exercised


def test_refinement_accepts_a_tight_but_free_passage():
    """A 4.5 m car driving straight through a gap 0.12 m wider than the car: clearance 0.06 m per
    side is below the coarse travel bound (0.1 m steps), so only the refinement can prove it free."""
    scene = Scene.build(
        name="gap", workspace=[[0, -5], [30, -5], [30, 5], [0, 5]],
        obstacles=[[[12, 0.985], [14, 0.985], [14, 3], [12, 3]], [[12, -3], [14, -3], [14, -0.985], [12, -0.985]]],
        start=[5.0, 0.0, 0.0], goal=[25.0, 0.0, 0.0], vehicle=vehicle_preset("sedan"),
    )
    checker = SegmentChecker(scene, reach=10.0, cap=0.3)
    n = 100
    start = np.array([8.0, 0.0, 0.0])
    samples = advance(start, np.arange(1, n + 1)[None, :] / n * 10.0, np.zeros((1, 1)))
    lb = checker.lower_bounds(samples.reshape(-1, 3))[None, :]
    margin = 0.02
    assert lb.min() == pytest.approx(0.06)
    assert motions_ok(checker, None, start, 0.3, samples, lb - margin, np.array([0.1]), np.array([0.0]), margin)[0]
    # with the gap narrowed to the margin the same motion is rejected
    assert not motions_ok(checker, None, start, 0.3, samples, lb - 0.07, np.array([0.1]), np.array([0.0]), 0.07)[0]
