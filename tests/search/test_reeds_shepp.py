"""Reeds–Shepp lengths: known optimal values, OMPL agreement, exact path endpoints."""

import math

import numpy as np
import pytest

from parkmind.scene.pose import wrap_angle
from parkmind.search.pieces import rs_pieces, sample_pieces
from parkmind.search.reeds_shepp import OmplReedsShepp, reeds_shepp_length, reeds_shepp_path, reeds_shepp_paths


def end_pose(q0, path):
    """Integrate the segments in closed form (independent of parkmind.search.pieces)."""
    x, y, th = q0
    for seg in path.segments:
        k = seg.curvature_sign / path.radius
        if k == 0:
            x += seg.length * math.cos(th)
            y += seg.length * math.sin(th)
        else:
            th2 = th + k * seg.length
            x += (math.sin(th2) - math.sin(th)) / k
            y -= (math.cos(th2) - math.cos(th)) / k
            th = th2
    return x, y, th


@pytest.mark.parametrize(
    "goal, radius, expected",
    [
        ((3.0, 0.0, 0.0), 1.0, 3.0),  # straight ahead
        ((-2.5, 0.0, 0.0), 1.0, 2.5),  # straight back
        ((1.0, 1.0, math.pi / 2), 1.0, math.pi / 2),  # quarter turn left, radius 1
        ((1.0, -1.0, -math.pi / 2), 1.0, math.pi / 2),  # quarter turn right
        ((-1.0, 1.0, -math.pi / 2), 1.0, math.pi / 2),  # quarter turn left, in reverse
        ((5.0, 5.0, math.pi / 2), 5.0, 5.0 * math.pi / 2),  # quarter turn, radius 5
        ((0.0, 2.0, math.pi), 1.0, math.pi),  # half circle (U-turn) of radius 1
        ((0.0, 0.0, math.pi), 1.0, math.pi),  # turn around on the spot: L+ R- L+, pi/3 each
        ((0.0, 0.0, 0.0), 1.0, 0.0),  # no motion
    ],
)
def test_known_optimal_lengths(goal, radius, expected):
    assert reeds_shepp_length((0.0, 0.0, 0.0), goal, radius) == pytest.approx(expected, abs=1e-12)
    assert OmplReedsShepp(radius).distance((0.0, 0.0, 0.0), goal) == pytest.approx(expected, abs=1e-12)


def test_turn_around_word():
    path = reeds_shepp_path((0.0, 0.0, 0.0), (0.0, 0.0, math.pi), 1.0)
    assert path.word == "LRL"
    assert [math.copysign(1, s.length) for s in path.segments] == [1, -1, 1]
    assert all(abs(s.length) == pytest.approx(math.pi / 3) for s in path.segments)


def test_agrees_with_ompl_and_ends_at_the_goal():
    rng = np.random.default_rng(7)
    ompl = OmplReedsShepp(2.5)
    for i in range(600):
        scale = (0.2, 2.0, 8.0, 30.0)[i % 4]
        q0 = (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-math.pi, math.pi))
        q1 = (q0[0] + rng.uniform(-scale, scale), q0[1] + rng.uniform(-scale, scale), rng.uniform(-4, 4))
        path = reeds_shepp_path(q0, q1, 2.5)
        assert path.length == pytest.approx(ompl.distance(q0, q1), abs=1e-9)
        x, y, th = end_pose(q0, path)
        assert math.hypot(x - q1[0], y - q1[1]) < 1e-9
        assert abs(wrap_angle(th - q1[2])) < 1e-9


def test_symmetric_and_scales_with_radius():
    rng = np.random.default_rng(3)
    for _ in range(100):
        q0 = tuple(rng.uniform(-3, 3, 3))
        q1 = tuple(rng.uniform(-3, 3, 3))
        d = reeds_shepp_length(q0, q1, 1.0)
        assert reeds_shepp_length(q1, q0, 1.0) == pytest.approx(d, abs=1e-9)
        scaled = reeds_shepp_length(tuple(np.multiply(q0, (4, 4, 1))), tuple(np.multiply(q1, (4, 4, 1))), 4.0)
        assert scaled == pytest.approx(4.0 * d, abs=1e-9)


def test_candidates_sorted_and_all_reach_the_goal():
    q0, q1 = (0.0, 0.0, 0.3), (2.0, -1.0, 2.5)
    paths = reeds_shepp_paths(q0, q1, 1.5)
    assert len(paths) > 3
    lengths = [p.length for p in paths]
    assert lengths == sorted(lengths)
    assert lengths[0] == pytest.approx(reeds_shepp_length(q0, q1, 1.5))
    for p in paths:
        x, y, th = end_pose(q0, p)
        assert math.hypot(x - q1[0], y - q1[1]) < 1e-9 and abs(wrap_angle(th - q1[2])) < 1e-9
    assert len(reeds_shepp_paths(q0, q1, 1.5, limit=2)) == 2


def test_pieces_sampling_matches_the_path():
    wheelbase, max_steer = 2.7, math.atan(2.7 / 5.0)  # radius 5 m
    q0, q1 = (1.0, 2.0, 0.4), (-3.0, 6.0, -2.0)
    path = reeds_shepp_path(q0, q1, 5.0)
    samp = sample_pieces(q0, rs_pieces(path, max_steer, wheelbase), 0.1)
    assert np.allclose(samp.poses[0], q0)
    assert np.hypot(*(samp.poses[-1, :2] - q1[:2])) < 1e-9
    assert abs(wrap_angle(samp.poses[-1, 2] - q1[2])) < 1e-9
    steps = np.hypot(*np.diff(samp.poses[:, :2], axis=0).T)
    assert steps.max() <= 0.1 + 1e-12


def test_rejects_bad_radius():
    with pytest.raises(ValueError, match="turning radius"):
        reeds_shepp_path((0, 0, 0), (1, 0, 0), 0.0)
