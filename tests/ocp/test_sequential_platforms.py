"""One plan file, two platforms: the segment OCPs take the kinematics from the scene's vehicle."""

import json
import math

import numpy as np

from parkmind.kinematics import model_for
from parkmind.ocp.sequential import initial_state, solve_plan
from parkmind.plan.schema import load_plan
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene import Scene, vehicle_preset
from parkmind.validation import validate

HALL = [[0, 0], [16, 0], [16, 10], [0, 10]]
KERB = [[5.0, 0.0], [9.0, 0.0], [9.0, 1.5], [5.0, 1.5]]


def hall(vehicle: str) -> Scene:
    return Scene.build(name=f"hall-{vehicle}", workspace=HALL, obstacles=[KERB], start=[3.0, 3.0, 0.0],
                       goal=[7.0, 5.0, 0.0], vehicle=vehicle_preset(vehicle))


def test_initial_state_has_the_models_size():
    for name in ("sedan", "diffdrive"):
        scene = hall(name)
        x0 = initial_state(scene)
        assert x0.shape == (model_for(scene.vehicle).nx,) and np.all(x0[3:] == 0.0)


def test_same_plan_file_gives_two_different_valid_trajectories(tmp_path):
    """Forward with a 2 m lane change to a staging pose, then reverse 3 m to the goal: the car
    follows arcs of radius >= 5 m, the robot may turn in place; both validate."""
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(json.dumps({"segments": [
        {"anchor": [11.0, 5.0, 0.0], "mode": "forward", "rationale": "lane change to the staging pose"},
        {"anchor": [7.0, 5.0, 0.0], "mode": "reverse", "rationale": "back to the goal"},
    ]}), encoding="utf-8")
    results = {}
    for name in ("sedan", "diffdrive"):
        scene = hall(name)
        res = solve_plan(scene, load_plan(plan_file, scene))
        assert res.success, (name, res.status, [s.diagnostics.summary for s in res.segments])
        assert res.trajectory.kinematics == model_for(scene.vehicle).name
        assert validate(scene, res.trajectory, res.grounded).ok
        results[name] = res
    car, robot = results["sedan"].trajectory, results["diffdrive"].trajectory
    assert set(car.fields) != set(robot.fields)  # delta/steer_rate vs omega/yaw_accel
    n = 50
    resample = lambda tr: np.column_stack([np.interp(np.linspace(0, tr.t[-1], n), tr.t, c) for c in (tr.x, tr.y)])  # noqa: E731
    assert np.max(np.hypot(*(resample(car) - resample(robot)).T)) > 0.3  # different paths
    assert results["diffdrive"].metrics.in_place_rotation_deg >= 0.0
    assert results["sedan"].metrics.in_place_rotation_deg == 0.0


def test_plan_that_needs_an_in_place_turn_validates():
    """A dead end 1.2 m wide: the robot (0.8 x 0.6 m, 1.0 m diagonal) must turn around where it
    stands, which no car-like model can do; the solution rotates with v = 0."""
    robot = vehicle_preset("diffdrive")
    scene = Scene.build(name="slot", workspace=[[0, 0], [1.2, 0], [1.2, 4.0], [0, 4.0]], obstacles=[],
                        start=[0.6, 3.0, math.pi / 2], goal=[0.6, 1.0, -math.pi / 2], vehicle=robot)
    plan = ManeuverPlan((PlanSegment(scene.goal, "forward", "turn around in place, then drive out"),))
    res = solve_plan(scene, plan)
    assert res.success, (res.status, [s.diagnostics.summary for s in res.segments])
    tr = res.trajectory
    assert res.metrics.in_place_rotation_deg > 45.0
    still = np.abs(tr.v) < 1e-3
    assert np.ptp(np.unwrap(tr.theta[still])) > math.radians(45.0)
