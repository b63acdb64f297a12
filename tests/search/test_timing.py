"""Time parametrisation: limits, rest at gear changes and the end, dynamic consistency."""

import math

import numpy as np
import pytest

from parkmind.scene.vehicle import vehicle_preset
from parkmind.search.pieces import make_piece, sample_pieces
from parkmind.search.timing import Limits, time_parametrize
from parkmind.validation.kinematics import rk4_lockstep

SEDAN = vehicle_preset("sedan")
L, DMAX = SEDAN.wheelbase, SEDAN.max_steer


def pieces():
    # forward: straight, full left, half right; reverse: full right, straight
    spec = [(1, 0.0, 2.0), (1, DMAX, 1.5), (1, -0.5 * DMAX, 1.0), (-1, -DMAX, 2.0), (-1, 0.0, 0.3)]
    return [make_piece(d, s, length, L) for d, s, length in spec]


def consistency(traj, wheelbase):
    """Largest knot mismatch when each interval is re-integrated from its knot (validator's RK4)."""
    dt = np.diff(traj.t)
    n = np.maximum(1, np.ceil(dt / 0.02)).astype(int)
    z0 = np.column_stack([traj.x, traj.y, traj.theta, traj.v, traj.delta])[:-1]
    u = np.column_stack([traj.a, traj.steer_rate])[:-1]
    end = rk4_lockstep(z0, u, dt / n, n, wheelbase)
    nxt = np.column_stack([traj.x, traj.y, traj.theta, traj.v, traj.delta])[1:]
    err = np.abs(end - nxt)
    return np.hypot(err[:, 0], err[:, 1]).max(), err[:, 2:].max()


@pytest.mark.parametrize("rolling", [False, True])
def test_limits_rest_and_consistency(rolling):
    ps = pieces()
    lim = Limits.of(SEDAN)
    tr = time_parametrize(np.array([1.0, 2.0, 0.3]), ps, lim, knot_spacing=0.1,
                          rolling=[rolling] * (len(ps) - 1), blend_length=0.5)
    tol = 1 + 1e-9
    assert np.all(np.abs(tr.v) <= lim.speed * tol)
    assert np.all(np.abs(tr.a) <= lim.accel * tol)
    assert np.all(np.abs(tr.delta) <= DMAX * tol)
    assert np.all(np.abs(tr.steer_rate) <= lim.steer_rate * tol)
    assert np.all(np.diff(tr.t) > 0)
    assert tr.v[0] == 0.0 and tr.v[-1] == 0.0 and tr.delta[0] == 0.0
    assert np.allclose(tr.poses[0], [1.0, 2.0, 0.3])
    pos_err, other_err = consistency(tr, L)
    assert pos_err < 1e-6 and other_err < 1e-6
    # gears: segment 0 forward, segment 1 reverse, full stop at the change
    assert set(tr.segment.tolist()) == {0, 1}
    assert np.all(tr.v[tr.segment == 0] >= 0.0) and np.all(tr.v[tr.segment == 1] <= 0.0)
    change = int(np.flatnonzero(np.diff(tr.segment))[0]) + 1
    assert tr.v[change] == 0.0


def test_stop_and_steer_follows_the_arcs_exactly():
    ps = pieces()
    start = np.array([1.0, 2.0, 0.3])
    tr = time_parametrize(start, ps, Limits.of(SEDAN), knot_spacing=0.1)
    end = sample_pieces(start, ps, 0.1).poses[-1]
    assert np.allclose(tr.poses[-1], end, atol=1e-12)
    # stops at every steering change: v = 0 where the steering moves
    moving_wheels = np.abs(tr.steer_rate[:-1]) > 0
    assert np.all(tr.v[:-1][moving_wheels] == 0.0) and np.all(tr.v[1:][moving_wheels] == 0.0)
    # path length is the sum of the pieces
    arc = 0.5 * (np.abs(tr.v[:-1]) + np.abs(tr.v[1:])) * np.diff(tr.t)
    assert arc.sum() == pytest.approx(sum(p.length for p in ps), rel=1e-9)


def test_rolling_blends_without_stopping_and_stays_close():
    ps = pieces()[:3]  # one gear, two steering changes
    start = np.zeros(3)
    roll = time_parametrize(start, ps, Limits.of(SEDAN), rolling=[True, True], blend_length=0.5)
    stop = time_parametrize(start, ps, Limits.of(SEDAN))
    assert np.all(roll.v[1:-1] > 0.0)  # never stops inside the gear
    assert roll.duration < stop.duration
    # the blended path ends within a few millimetres and a few mrad of the exact one
    d = roll.poses[-1] - stop.poses[-1]
    assert math.hypot(d[0], d[1]) < 0.01 and abs(d[2]) < 0.005


def test_speed_limit_option():
    tr = time_parametrize(np.zeros(3), [make_piece(1, 0.0, 20.0, L)], Limits.of(SEDAN, speed=0.3))
    assert np.abs(tr.v).max() == pytest.approx(0.3)


def test_empty_path_is_a_standstill():
    tr = time_parametrize(np.array([1.0, 1.0, 0.5]), [], Limits.of(SEDAN))
    assert len(tr) == 2 and np.all(tr.v == 0.0) and np.allclose(tr.poses, [[1.0, 1.0, 0.5]] * 2)
