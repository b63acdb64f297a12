"""Physics sanity of the kinematic bicycle (eq. 7) and its integrators."""

import math

import casadi as ca
import numpy as np
import pytest

from parkmind.ocp.model import bicycle_rhs, simulate, step, turning_radius
from parkmind.scene import vehicle_preset

L = vehicle_preset("sedan").wheelbase  # [m]


@pytest.mark.parametrize("speed", [1.5, -1.0])
def test_straight_line_at_constant_speed(speed):
    x0 = np.array([1.0, 2.0, 0.6, speed, 0.0])
    xs = simulate(x0, np.zeros((40, 2)), 0.1, L)
    t = 0.1 * np.arange(41)
    np.testing.assert_allclose(xs[:, 0], 1.0 + speed * t * math.cos(0.6), atol=1e-12)
    np.testing.assert_allclose(xs[:, 1], 2.0 + speed * t * math.sin(0.6), atol=1e-12)
    np.testing.assert_allclose(xs[:, 2:], np.tile(x0[2:], (41, 1)), atol=1e-12)


@pytest.mark.parametrize("speed,delta", [(1.0, 0.3), (-0.8, 0.3), (1.2, -0.45)])
def test_constant_steering_follows_circle_of_radius_L_over_tan_delta(speed, delta):
    x0 = np.array([0.0, 0.0, 0.0, speed, delta])
    xs = simulate(x0, np.zeros((200, 2)), 0.05, L)
    R = turning_radius(delta, L)  # signed: > 0 turns left
    centre = np.array([0.0, R])  # heading 0 at the origin: centre on the +y side for left turns
    np.testing.assert_allclose(np.hypot(xs[:, 0] - centre[0], xs[:, 1] - centre[1]), abs(R), atol=1e-6)
    t = 0.05 * np.arange(201)
    np.testing.assert_allclose(xs[:, 2], speed * math.tan(delta) / L * t, atol=1e-9)  # theta' = v tan(delta) / L
    # heading stays tangent to the circle: direction of motion = sign(v) * (cos, sin)
    d = np.diff(xs[:, :2], axis=0)
    mid_theta = 0.5 * (xs[1:, 2] + xs[:-1, 2])
    cosang = (d[:, 0] * np.cos(mid_theta) + d[:, 1] * np.sin(mid_theta)) / np.linalg.norm(d, axis=1)
    np.testing.assert_allclose(cosang, np.sign(speed), atol=1e-6)


def test_acceleration_and_steering_rate_integrate_exactly():
    # v = a t and delta = w t are polynomials RK4 integrates exactly; x with theta = 0 is a t^2 / 2
    xs = simulate(np.zeros(5), np.tile([0.5, 0.0], (20, 1)), 0.1, L)
    t = 0.1 * np.arange(21)
    np.testing.assert_allclose(xs[:, 3], 0.5 * t, atol=1e-12)
    np.testing.assert_allclose(xs[:, 0], 0.25 * t**2, atol=1e-12)
    xs = simulate(np.zeros(5), np.tile([0.0, 0.2], (10, 1)), 0.1, L)
    np.testing.assert_allclose(xs[:, 4], 0.2 * 0.1 * np.arange(11), atol=1e-12)


def test_casadi_and_numpy_models_agree():
    x, u = ca.SX.sym("x", 5), ca.SX.sym("u", 2)
    f = ca.Function("f", [x, u], [step(x, u, 0.2, L, lib=ca)])
    x0, u0 = np.array([0.3, -1.0, 2.0, -0.7, 0.35]), np.array([0.4, -0.3])
    np.testing.assert_allclose(np.asarray(f(x0, u0)).ravel(), step(x0, u0, 0.2, L), atol=1e-14)
    rhs = ca.Function("rhs", [x, u], [bicycle_rhs(x, u, L, lib=ca)])
    np.testing.assert_allclose(np.asarray(rhs(x0, u0)).ravel(), bicycle_rhs(x0, u0, L), atol=1e-14)


def test_rk4_is_far_more_accurate_than_euler_on_a_circle():
    x0 = np.array([0.0, 0.0, 0.0, 1.0, 0.4])
    R = turning_radius(0.4, L)
    err = {}
    for integ in ("rk4", "euler"):
        xs = simulate(x0, np.zeros((20, 2)), 0.25, L, integrator=integ)
        err[integ] = abs(np.hypot(xs[-1, 0], xs[-1, 1] - R) - R)
    assert err["rk4"] < 1e-4 < err["euler"]


def test_unknown_integrator_is_rejected():
    with pytest.raises(ValueError, match="integrator"):
        step(np.zeros(5), np.zeros(2), 0.1, L, integrator="midpoint")
