"""docs/adding-a-platform.md, step by step, with a toy model: the kinematic bicycle seen from
its front axle (a different reference point: x' = v cos(theta + delta), y' = v sin(theta +
delta), theta' = v sin(delta) / L)."""

import math

import numpy as np
import pytest

from parkmind.kinematics import Bicycle, get_model, register_model
from parkmind.ocp.sequential import solve_plan
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene import Scene
from parkmind.scene.vehicle import VehicleParams
from parkmind.trajectory import Trajectory
from parkmind.validation import compute_metrics, validate


# step 1: the model (subclass an existing one and override what differs)
class FrontAxleBicycle(Bicycle):
    name = "front-bicycle"
    description = "kinematic bicycle, reference point at the front axle"

    def rhs(self, x, u, params, lib=np):
        wheelbase = params[0]
        heading = x[2] + x[4]
        rhs = [x[3] * lib.cos(heading), x[3] * lib.sin(heading), x[3] * lib.sin(x[4]) / wheelbase, u[0], u[1]]
        return np.array(rhs, dtype=float) if lib is np else lib.vertcat(*rhs)

    def rhs_batch(self, z, u, params):
        return np.array([self.rhs(zi, ui, params) for zi, ui in zip(z, u)]).reshape(z.shape)

    def excursion_bound(self, vehicle, X, U, dt):
        """Loose but safe: every corner moves at most ``(|v| + r |theta'|) dt`` and stays within
        half its path length of its chord."""
        X = np.asarray(X, dtype=float)
        v = np.maximum(np.abs(X[:-1, 3]), np.abs(X[1:, 3]))
        yaw = v * np.sin(np.maximum(np.abs(X[:-1, 4]), np.abs(X[1:, 4]))) / vehicle.wheelbase
        return 0.5 * (v + vehicle.circumradius * yaw) * dt

    def yaw_rate_bound(self, z0, u, dt, vehicle):
        speed = np.maximum(np.abs(z0[:, 3]), np.abs(z0[:, 3] + u[:, 0] * dt))
        return speed / vehicle.wheelbase

    def curvature(self, trajectory, vehicle):
        return np.sin(trajectory.delta) / vehicle.wheelbase


@pytest.fixture(scope="module")
def model():
    return register_model(FrontAxleBicycle)  # step 2


def front_car() -> VehicleParams:  # step 3: a vehicle with that kinematics
    return VehicleParams(name="front-car", kinematics="front-bicycle", length=4.5, width=1.85, wheelbase=2.7,
                         rear_overhang=3.6, min_turning_radius=5.0)


def test_registered_model_is_found(model):
    assert get_model("front-bicycle") is model
    assert model.rhs(np.array([0, 0, 0, 1.0, 0.3]), np.zeros(2), (2.7,))[1] == pytest.approx(math.sin(0.3))


def test_plan_solves_validates_and_serialises_with_the_toy_model(model):
    scene = Scene.build(name="toy", workspace=[[0, 0], [30, 0], [30, 14], [0, 14]], obstacles=[],
                        start=[5.0, 5.0, 0.0], goal=[14.0, 7.0, 0.0], vehicle=front_car())
    res = solve_plan(scene, ManeuverPlan((PlanSegment(scene.goal, "forward", "lane change"),)))
    assert res.success, [s.diagnostics.summary for s in res.segments]
    tr = res.trajectory
    assert tr.kinematics == "front-bicycle" and tr.fields == ("t", "x", "y", "theta", "v", "delta", "a", "steer_rate")
    assert validate(scene, tr, res.grounded).ok
    again = Trajectory.from_dict(tr.to_dict())
    assert again.kinematics == "front-bicycle" and np.array_equal(again.states, tr.states)
    assert compute_metrics(tr, scene).mean_abs_curvature > 0.0
    # the car's rear-axle model does not reproduce it: the dynamics check tells the two apart
    car = Trajectory(**{name: getattr(tr, name) for name in tr.fields}, segment=tr.segment)
    car_scene = Scene.build(name="car", workspace=[[0, 0], [30, 0], [30, 14], [0, 14]], obstacles=[],
                            start=[5.0, 5.0, 0.0], goal=[14.0, 7.0, 0.0],
                            vehicle=VehicleParams(name="car", length=4.5, width=1.85, wheelbase=2.7,
                                                  rear_overhang=0.9, min_turning_radius=5.0))
    assert "dynamics" in validate(car_scene, car, res.grounded).kinds()
