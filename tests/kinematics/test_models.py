"""Physics sanity of the kinematic models and the registry's capability checks."""

import math

import casadi as ca
import numpy as np
import pytest

from parkmind.errors import UnsupportedPlatformError
from parkmind.kinematics import Bicycle, DiffDrive, get_model, known_models, model_for, require
from parkmind.scene.vehicle import DIFFDRIVE, SEDAN

ROBOT = DiffDrive()


def test_registry_knows_the_car_and_the_robot():
    assert {"bicycle", "diffdrive"} <= set(known_models())
    assert model_for(SEDAN).name == "bicycle" and model_for(DIFFDRIVE).name == "diffdrive"
    assert get_model("diffdrive").state_names == ("x", "y", "theta", "v", "omega")
    with pytest.raises(UnsupportedPlatformError, match="unknown kinematics 'hovercraft'"):
        get_model("hovercraft")


def test_unicycle_integrates_straight_motion_exactly():
    x0 = np.array([1.0, 2.0, math.radians(30.0), 0.5, 0.0])
    xs = ROBOT.simulate(x0, np.zeros((20, 2)), 0.1, DIFFDRIVE)  # constant speed, no turn: 2 s
    dist = 0.5 * 2.0
    np.testing.assert_allclose(xs[-1], [1.0 + dist * math.cos(x0[2]), 2.0 + dist * math.sin(x0[2]), x0[2], 0.5, 0.0],
                               atol=1e-14)
    # accelerating straight: s = v0 t + a t^2 / 2 (RK4 is exact for polynomials of degree <= 4)
    xs = ROBOT.simulate([0, 0, 0, 0, 0], np.tile([0.4, 0.0], (10, 1)), 0.1, DIFFDRIVE)
    assert xs[-1, 0] == pytest.approx(0.5 * 0.4 * 1.0**2, abs=1e-14)
    assert xs[-1, 1] == 0.0 and xs[-1, 3] == pytest.approx(0.4, abs=1e-14)


def test_unicycle_rotates_in_place_exactly():
    xs = ROBOT.simulate([2.0, 3.0, 0.1, 0.0, 0.0], np.tile([0.0, 0.5], (10, 1)), 0.2, DIFFDRIVE)
    t = 2.0
    np.testing.assert_allclose(xs[-1], [2.0, 3.0, 0.1 + 0.5 * 0.5 * t**2, 0.0, 0.5 * t], atol=1e-13)
    assert np.all(xs[:, :2] == [2.0, 3.0])  # the reference point never moves


def test_bicycle_cannot_turn_in_place_but_the_robot_can():
    still = np.array([0.0, 0.0, 0.0, 0.0, 0.3])
    assert Bicycle().rhs(still, [0.0, 0.0], (2.7,))[2] == 0.0  # steering at rest does not turn the car
    assert ROBOT.rhs(still, [0.0, 0.0], ())[2] == 0.3
    assert ROBOT.turns_in_place and not Bicycle().turns_in_place


def test_casadi_and_numpy_right_hand_sides_agree():
    for model, vehicle in ((Bicycle(), SEDAN), (ROBOT, DIFFDRIVE)):
        x, u = ca.SX.sym("x", model.nx), ca.SX.sym("u", model.nu)
        params = model.parameters(vehicle)
        fn = ca.Function("f", [x, u], [model.rhs(x, u, params, lib=ca)])
        x0, u0 = np.array([0.3, -0.2, 0.7, 1.1, 0.2]), np.array([0.4, -0.3])
        np.testing.assert_allclose(np.asarray(fn(x0, u0)).ravel(), model.rhs(x0, u0, params), atol=1e-14)
        np.testing.assert_allclose(model.rhs_batch(x0[None], u0[None], params)[0], model.rhs(x0, u0, params), atol=1e-14)


def test_bounds_come_from_the_vehicle():
    lo, hi = ROBOT.state_bounds(DIFFDRIVE)
    assert hi[3] == DIFFDRIVE.max_speed and hi[4] == DIFFDRIVE.max_yaw_rate and lo[4] == -DIFFDRIVE.max_yaw_rate
    assert tuple(ROBOT.control_bounds(DIFFDRIVE)[1]) == (DIFFDRIVE.max_accel, DIFFDRIVE.max_yaw_accel)
    assert ROBOT.mode_speed_bounds(DIFFDRIVE, +1) == (0.0, DIFFDRIVE.max_speed)  # forward: v >= 0 (omega free)
    assert ROBOT.mode_speed_bounds(DIFFDRIVE, -1) == (-DIFFDRIVE.max_speed, 0.0)
    assert Bicycle().state_bounds(SEDAN)[1][4] == pytest.approx(SEDAN.max_steer)
    assert [lim.kind for lim in ROBOT.limits(DIFFDRIVE)] == ["speed_limit", "accel_limit", "yaw_rate_limit", "yaw_accel_limit"]


def test_excursion_bound_covers_a_sampled_rotation():
    """The swept footprint of a turn in place stays within the bound of the hull of its ends."""
    X = np.array([[0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.3, 0.0, 0.6]])
    U = np.array([[0.0, 1.2]])
    bound = ROBOT.excursion_bound(DIFFDRIVE, X, U, 0.5)[0]
    r = ROBOT.circumradius(DIFFDRIVE)
    assert r * (1.0 - math.cos(0.15)) <= bound <= 0.05  # at least the corner arc's sagitta, below d_safe


def test_require_refuses_with_a_clear_message():
    assert require(SEDAN, "x", supported=("bicycle",)).name == "bicycle"
    with pytest.raises(UnsupportedPlatformError, match="Stanley does not support vehicle 'diffdrive'.*needs kinematics bicycle"):
        require(DIFFDRIVE, "Stanley", supported=("bicycle",))
