"""Raster signed-distance field against exact shapely signed distances."""


import numpy as np
import pytest
import shapely

from parkmind.geometry.sdf import EXACT_BAND, FAR_BOUND, NEAR_BOUND, SignedDistanceField
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset


def make_scene(obstacles, workspace):
    return Scene.build(
        name="t", workspace=workspace, obstacles=obstacles, start=[0, 0, 0], goal=[0, 0, 0],
        vehicle=vehicle_preset("sedan"), check=False,
    )


def box(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


L_WS = [[0, 0], [14, 0], [14, 5], [6, 5], [6, 12], [0, 12]]
OBSTACLES = [
    [[1, 1], [4, 1], [4, 2], [2, 2], [2, 4], [1, 4]],  # L
    [[8, 1], [10, 2], [9, 3.5]],  # triangle
    [[3, 7], [3.02, 7], [3.02, 10], [3, 10]],  # a sliver thinner than any resolution used here
]


def exact_sd(free, pts):
    d = shapely.distance(shapely.points(pts), free.boundary)
    return np.where(shapely.contains_xy(free, pts[:, 0], pts[:, 1]), d, -d)


@pytest.fixture(scope="module")
def scene():
    return make_scene(OBSTACLES, L_WS)


@pytest.mark.parametrize("resolution", [0.05, 0.1, 0.25])
def test_agrees_with_shapely_within_stated_bounds(scene, resolution):
    sdf = SignedDistanceField.from_scene(scene, resolution=resolution, padding=1.0)
    assert sdf.resolution == resolution
    minx, miny, maxx, maxy = sdf.extent
    assert minx <= -1.0 and miny <= -1.0 and maxx >= 15.0 and maxy >= 13.0
    rng = np.random.default_rng(int(100 * resolution))
    pts = rng.uniform([minx, miny], [maxx, maxy], (20000, 2))
    # plus points hugging the boundary, where the bound matters most
    edge = shapely.get_coordinates(shapely.segmentize(scene.free_space.boundary, 0.05))
    pts = np.vstack([pts, edge + rng.normal(0, 0.05, edge.shape)])
    exact = exact_sd(scene.free_space, pts)
    err = np.abs(sdf(pts) - exact)
    h = resolution
    assert err.max() <= FAR_BOUND * h + 1e-9
    near = np.abs(exact) <= (EXACT_BAND - 2.3) * h
    assert err[near].max() <= NEAR_BOUND * h + 1e-9
    # the proved bounds are worst cases; in free space it is within one cell in practice (measured 0.69 h)
    assert err[exact > 0].max() <= h
    assert err.mean() <= 0.1 * h
    assert np.sign(sdf(pts))[np.abs(exact) > h].tolist() == np.sign(exact)[np.abs(exact) > h].tolist()


def test_exact_values_in_simple_room():
    scene = make_scene([box(4, 1, 5, 2)], box(0, 0, 10, 5))
    sdf = SignedDistanceField.from_scene(scene, resolution=0.1, padding=0.5)
    # nodes: (2, 1) is 1 m from the bottom wall; (4.5, 1.5) is 0.5 m deep in the box; (-0.5, 2) is outside W
    pts = np.array([[2.0, 1.0], [4.5, 1.5], [-0.5, 2.0], [7.0, 1.5]])
    np.testing.assert_allclose(sdf(pts), [1.0, -0.5, -0.5, 1.5], atol=1e-9)
    assert sdf(np.array([2.0, 1.0])).shape == ()
    assert sdf(np.zeros((3, 4, 2))).shape == (3, 4)


def test_thin_obstacle_is_not_lost(scene):
    sdf = SignedDistanceField.from_scene(scene, resolution=0.25)
    # on the 2 cm sliver and just beside it the field is (almost) zero, not the distance to the L
    along = np.c_[np.full(20, 3.01), np.linspace(7.2, 9.8, 20)]
    assert np.all(np.abs(sdf(along)) <= NEAR_BOUND * 0.25 + 1e-9)
    assert np.all(sdf(along + [0.5, 0.0]) <= 0.5 + 1e-9)


def test_gradient_matches_finite_differences_and_is_unit_near_walls():
    scene = make_scene([box(4, 1, 5, 2)], box(0, 0, 10, 5))
    sdf = SignedDistanceField.from_scene(scene, resolution=0.1)
    rng = np.random.default_rng(1)
    pts = rng.uniform([-0.8, -0.8], [10.8, 5.8], (500, 2))
    eps = 1e-6
    fd = np.stack([(sdf(pts + [eps, 0]) - sdf(pts - [eps, 0])) / (2 * eps),
                   (sdf(pts + [0, eps]) - sdf(pts - [0, eps])) / (2 * eps)], axis=-1)
    # exclude points within eps of a cell edge, where the interpolant has a kink
    f = (pts - sdf.origin) / sdf.resolution
    smooth = np.all(np.abs(f - np.rint(f)) > 1e-3, axis=1)
    np.testing.assert_allclose(sdf.gradient(pts)[smooth], fd[smooth], atol=1e-5)
    # 0.3 m above the bottom wall, away from the box: gradient points up with unit length
    g = sdf.gradient(np.array([[8.03, 0.33], [1.51, 0.27]]))
    np.testing.assert_allclose(g, [[0.0, 1.0], [0.0, 1.0]], atol=1e-9)


def test_extrapolation_outside_grid_is_conservative():
    scene = make_scene([], box(0, 0, 10, 5))
    sdf = SignedDistanceField.from_scene(scene, resolution=0.1, padding=0.5)
    far = np.array([[-3.0, 2.0], [12.0, 9.0], [4.0, -7.0]])
    exact = exact_sd(scene.free_space, far)
    got = sdf(far)
    assert np.all(got <= exact + 1e-9)  # never optimistic
    np.testing.assert_allclose(got[[0, 2]], exact[[0, 2]], atol=1e-9)  # exact straight out of a wall
    assert got[1] >= exact[1] - 0.1  # corner: the clamped point is at most a padding off
    g = sdf.gradient(np.array([-3.0, 2.0]))
    np.testing.assert_allclose(g, [1.0, 0.0], atol=1e-9)


def test_bad_arguments():
    scene = make_scene([], box(0, 0, 10, 5))
    with pytest.raises(ValueError, match="resolution"):
        SignedDistanceField.from_scene(scene, resolution=0.0)
    with pytest.raises(ValueError, match="padding"):
        SignedDistanceField.from_scene(scene, padding=-1.0)
    sdf = SignedDistanceField.from_scene(scene, resolution=0.5)
    with pytest.raises(ValueError, match="shape"):
        sdf(np.zeros((4, 3)))
