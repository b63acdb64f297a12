"""The vectorised Dubins paths of the geometric decider agree with OMPL's (the OCP's guesses)."""

from __future__ import annotations

import math

import numpy as np
import ompl.base as ob
import pytest

from parkmind.decision.geometric import dubins, hermite
from parkmind.ocp.guess import hermite_path

RADIUS = 5.0  # [m]


def _ompl(radius: float):
    space = ob.DubinsStateSpace(radius)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-1e4)
    bounds.setHigh(1e4)
    space.setBounds(bounds)
    return space, space.allocState(), space.allocState(), space.allocState()


def _set(state, p):
    state.setX(float(p[0]))
    state.setY(float(p[1]))
    state.setYaw(float(p[2]))


def test_lengths_and_sampled_poses_match_ompl_on_random_pairs():
    rng = np.random.default_rng(7)
    n = 400
    a = np.column_stack([rng.uniform(-12, 12, n), rng.uniform(-12, 12, n), rng.uniform(-4, 4, n)])
    b = np.column_stack([rng.uniform(-12, 12, n), rng.uniform(-12, 12, n), rng.uniform(-4, 4, n)])
    b[:80] = a[:80] + rng.normal(0.0, 0.4, (80, 3))  # near pairs: short paths and loops
    length, turns, seg = dubins.shortest(a, b, RADIUS)
    fractions = np.linspace(0.0, 1.0, 7)
    poses = dubins.sample(a, turns, seg, RADIUS, fractions)
    space, sa, sb, sm = _ompl(RADIUS)
    for i in range(n):
        _set(sa, a[i])
        _set(sb, b[i])
        assert math.isclose(length[i], space.distance(sa, sb), rel_tol=1e-9, abs_tol=1e-9)
        for k, f in enumerate(fractions):
            space.interpolate(sa, sb, float(f), sm)
            assert np.hypot(poses[i, k, 0] - sm.getX(), poses[i, k, 1] - sm.getY()) < 1e-7


def test_path_ends_at_the_goal_pose_and_segment_lengths_add_up():
    a = np.array([[0.0, 0.0, 0.3]])
    b = np.array([[6.0, 4.0, 2.0]])
    length, turns, seg = dubins.shortest(a, b, RADIUS)
    end = dubins.sample(a, turns, seg, RADIUS, np.array([1.0]))[0, 0]
    assert np.allclose(end[:2], b[0, :2], atol=1e-9)
    assert math.isclose(math.remainder(end[2] - b[0, 2], 2 * math.pi), 0.0, abs_tol=1e-9)
    assert math.isclose(float(seg.sum()), float(length[0]), rel_tol=1e-12)


def test_a_pure_arc_is_its_own_shortest_path():
    # a quarter circle to the left at the radius: one L segment of length R * pi / 2
    a = np.array([[0.0, 0.0, 0.0]])
    b = np.array([[RADIUS, RADIUS, math.pi / 2]])
    length, turns, seg = dubins.shortest(a, b, RADIUS)
    assert math.isclose(float(length[0]), RADIUS * math.pi / 2, rel_tol=1e-9)
    assert int(np.count_nonzero(seg[0] > 1e-9)) == 1


def test_batched_hermite_curves_are_the_ocps_hermite_guess():
    a = np.array([[0.0, 0.0, 0.2], [3.0, 1.0, -2.0]])
    b = np.array([[2.5, 0.8, 0.9], [1.0, 4.0, 1.0]])
    fractions = np.linspace(0.0, 1.0, 11)
    poses, _, kappa = hermite.sample(a, b, 1, fractions)
    length = hermite.sample(a, b, 1, np.linspace(0.0, 1.0, 401))[1]
    for i in range(2):
        s, ref, _ = hermite_path(a[i], b[i], 1, 2.7, 0.5, spacing=0.001)
        assert length[i] == pytest.approx(s[-1], rel=1e-3)
        for k, u in enumerate(fractions):
            # the OCP samples the same curve uniformly in the parameter
            j = int(round(u * (len(ref) - 1)))
            assert np.hypot(*(poses[i, k, :2] - ref[j, :2])) < 5e-3
    assert np.all(kappa > 0.0)
