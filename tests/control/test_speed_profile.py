import math

import numpy as np

from parkmind.control import ControllerParams, speed_profile
from parkmind.control.reference import SegmentPath, gear_segments
from parkmind.scene.vehicle import SEDAN

P = ControllerParams()


def _profile(ref, params=P, index=0):
    a, b, d = gear_segments(ref)[index]
    path = SegmentPath.from_reference(ref, a, b, d, SEDAN.wheelbase)
    return path, speed_profile(path, params, SEDAN)


def test_cap_braking_and_stop_at_the_end(make_reference):
    path, prof = _profile(make_reference([(0.5, 0.0, 20)], dt=0.1))  # reference faster than the cap
    v = prof.speed
    assert v[-1] == 0.0 and v.max() <= P.cruise_speed + 1e-12
    assert math.isclose(v.max(), P.cruise_speed)
    dv2 = np.diff(prof.v2) / np.diff(prof.s)
    assert np.all(np.abs(dv2) <= 2 * P.profile_accel + 1e-9)
    # the final approach is the braking curve v = sqrt(2 a d)
    for d in (0.01, 0.03, 0.07):
        v_t, a_ff = prof.target(path.length - d)
        assert math.isclose(v_t, math.sqrt(2 * P.profile_accel * d), rel_tol=1e-9)
        assert math.isclose(a_ff, -P.profile_accel, rel_tol=1e-9)
    assert prof.target(path.length + 1.0)[0] == 0.0  # clamped beyond the end


def test_steering_step_slows_the_car_before_it(make_reference):
    ref = make_reference([(0.3, 0.0, 10), (0.3, 0.4, 10)], dt=0.1)
    path, prof = _profile(ref)
    k = int(np.argmax(np.abs(np.diff(path.delta)) > 0))  # the knot before the step
    assert prof.limit[k] == P.min_speed  # 0.4 rad within 3 cm is far beyond the steering-rate bound
    v = prof.speed
    assert math.isclose(v[k], P.min_speed)
    s_slow = path.s[k] - (P.cruise_speed**2 - P.min_speed**2) / (2 * P.profile_accel)
    ramp = (P.cruise_speed**2 - P.min_speed**2) / (2 * P.profile_accel)  # start-up from min_speed
    cruising = (path.s > ramp + 1e-9) & (path.s < s_slow - 1e-9)
    assert np.all(v[cruising] >= P.cruise_speed - 1e-12)  # braking starts just in time
    assert np.all(v[(path.s > s_slow + 0.05) & (path.s < path.s[k])] < P.cruise_speed)


def test_steering_rate_and_curvature_bounds(make_reference):
    # steering ramps at 0.2 rad per 0.3 m of path = 0.667 rad/m -> v <= 0.8 * 0.7 / 0.667 = 0.84 (no limit)
    # but at 1.5 rad/m: v <= 0.373 (no limit); at 3 rad/m: 0.187 m/s
    dt, n = 0.1, 200
    s = 0.03 * np.arange(n)  # 3 cm per knot
    delta = np.clip(3.0 * (s - 2.0), 0.0, 0.45)  # 3 rad/m ramp from s = 2 m
    kappa = np.tan(delta) / SEDAN.wheelbase
    theta = np.concatenate([[0.0], np.cumsum(kappa[:-1] * 0.03)])
    x = np.concatenate([[0.0], np.cumsum(0.03 * np.cos(theta[:-1]))])
    y = np.concatenate([[0.0], np.cumsum(0.03 * np.sin(theta[:-1]))])
    from parkmind.trajectory import Trajectory

    v = np.full(n, 0.3)
    ref = Trajectory(dt * np.arange(n), x, y, theta, v, delta, 0 * v, 0 * v)
    path, prof = _profile(ref, ControllerParams(max_lateral_accel=0.0))
    ramp = (path.s > 2.05) & (path.s < 2.1)
    assert np.allclose(prof.limit[ramp], 0.8 * 0.7 / 3.0, rtol=0.02)
    _, prof2 = _profile(ref, ControllerParams(max_lateral_accel=0.005))
    end = path.s > 2.5  # delta = 0.45: kappa = 0.179 1/m -> v <= sqrt(0.005 / 0.179) = 0.167
    assert np.allclose(prof2.limit[end], math.sqrt(0.005 * SEDAN.wheelbase / math.tan(0.45)), rtol=1e-6)


def test_duration_matches_constant_acceleration(make_reference):
    path, prof = _profile(make_reference([(0.3, 0.0, 40)], dt=0.1))  # 12 m
    a, vc, vs = P.profile_accel, P.cruise_speed, P.min_speed
    expected = (vc - vs) / a + vc / a + (12.0 - (vc**2 - vs**2) / (2 * a) - vc**2 / (2 * a)) / vc
    assert math.isclose(prof.duration(), expected, rel_tol=1e-3)
