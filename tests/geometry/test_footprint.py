"""Footprint F(p) against hand-computed corners (sedan: rear overhang 0.90, length 4.50, width 1.85)."""

import math

import numpy as np
import pytest

from parkmind.geometry.footprint import body_corners, footprint, footprint_corners, footprints
from parkmind.scene.pose import Pose
from parkmind.scene.vehicle import vehicle_preset

SEDAN = vehicle_preset("sedan")


def test_body_corners_sedan():
    # rear bumper 0.90 behind the rear axle, front bumper 3.60 ahead, half width 0.925; CCW from rear-right
    expected = [[-0.90, -0.925], [3.60, -0.925], [3.60, 0.925], [-0.90, 0.925]]
    np.testing.assert_allclose(body_corners(SEDAN), expected, atol=1e-12)


def test_corners_heading_zero_translated():
    got = footprint_corners(SEDAN, Pose(10.0, -2.0, 0.0))
    np.testing.assert_allclose(got, [[9.1, -2.925], [13.6, -2.925], [13.6, -1.075], [9.1, -1.075]], atol=1e-12)


def test_corners_heading_quarter_turn():
    # rotating by +90 deg maps body (u, v) to (-v, u)
    got = footprint_corners(SEDAN, (1.0, 2.0, math.pi / 2))
    expected = [[1.925, 1.1], [1.925, 5.6], [0.075, 5.6], [0.075, 1.1]]
    np.testing.assert_allclose(got, expected, atol=1e-12)


def test_corners_heading_45_degrees():
    c = math.sqrt(0.5)
    got = footprint_corners(SEDAN, (0.0, 0.0, math.pi / 4))
    # front-left corner (3.6, 0.925) rotated by 45 deg
    np.testing.assert_allclose(got[2], [c * (3.6 - 0.925), c * (3.6 + 0.925)], atol=1e-12)
    # rear-right corner (-0.9, -0.925)
    np.testing.assert_allclose(got[0], [c * (-0.9 + 0.925), c * (-0.9 - 0.925)], atol=1e-12)


def test_polygon_area_orientation_and_reference_point():
    fp = footprint(SEDAN, Pose(3.0, 4.0, 0.7))
    assert fp.is_valid
    assert fp.area == pytest.approx(4.5 * 1.85, rel=1e-12)
    assert fp.exterior.is_ccw
    assert fp.contains(fp.centroid)
    # the reference point (rear axle) is inside, 0.9 m ahead of the rear bumper
    from shapely.geometry import Point

    assert fp.contains(Point(3.0, 4.0))
    # centroid is center_offset = 1.35 m ahead of the reference point along the heading
    np.testing.assert_allclose(
        [fp.centroid.x, fp.centroid.y], [3.0 + 1.35 * math.cos(0.7), 4.0 + 1.35 * math.sin(0.7)], atol=1e-12
    )


def test_batched_matches_single():
    rng = np.random.default_rng(3)
    poses = np.c_[rng.uniform(-5, 5, (20, 2)), rng.uniform(-4, 4, 20)]
    batched = footprint_corners(SEDAN, poses)
    assert batched.shape == (20, 4, 2)
    for k, p in enumerate(poses):
        np.testing.assert_allclose(batched[k], footprint_corners(SEDAN, p), atol=1e-12)
    polys = footprints(SEDAN, poses)
    assert polys.shape == (20,)
    for k, p in enumerate(poses):
        assert polys[k].equals(footprint(SEDAN, p))
