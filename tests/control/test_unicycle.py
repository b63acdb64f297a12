"""The unicycle tracker (control.unicycle): rotate in place when the heading error is large, then track."""

import math

import numpy as np

from parkmind.control import simulate
from parkmind.control.unicycle import UnicycleParams, simulate_unicycle
from parkmind.kinematics import DiffDrive
from parkmind.scene import Scene, vehicle_preset
from parkmind.trajectory import Trajectory

ROBOT = vehicle_preset("diffdrive")


def room() -> Scene:
    return Scene.build(name="room", workspace=[[0, 0], [6, 0], [6, 4], [0, 4]], obstacles=[], start=[1.0, 1.0, 0.0],
                       goal=[3.0, 1.0, math.pi / 2], vehicle=ROBOT)


def reference() -> Trajectory:
    """Drive 1 m along +x, stop, rotate 1.44 rad in place."""
    dt, model = 0.1, DiffDrive()
    u = [[0.4, 0.0]] * 10 + [[0.0, 0.0]] * 15 + [[-0.4, 0.0]] * 10 + [[0.0, 1.0]] * 12 + [[0.0, -1.0]] * 12
    X = model.simulate([1.0, 1.0, 0.0, 0.0, 0.0], np.array(u), dt, ROBOT)
    X[-1, 4] = 0.0
    return Trajectory.from_arrays(dt * np.arange(len(X)), X, np.array(u), kinematics="diffdrive")


def test_tracks_a_reference_with_an_in_place_rotation():
    ref = reference()
    assert abs(ref.x[-1] - 2.0) < 1e-9 and abs(ref.theta[-1] - 1.44) < 1e-9
    scene = Scene.build(name="room", workspace=[[0, 0], [6, 0], [6, 4], [0, 4]], obstacles=[], start=[1.0, 1.0, 0.0],
                        goal=[ref.x[-1], ref.y[-1], ref.theta[-1]], vehicle=ROBOT)
    res = simulate(scene, ref)  # dispatches to the unicycle tracker
    assert res.status == "reached" and res.success, res.message
    assert res.max_lateral_error < 0.05 and res.final_position_error < 0.05
    tr = res.trajectory
    assert tr.kinematics == "diffdrive" and np.max(np.abs(tr.omega)) <= ROBOT.max_yaw_rate + 1e-9


def test_large_heading_error_rotates_in_place_first():
    ref = reference()
    scene = Scene.build(name="room", workspace=[[0, 0], [6, 0], [6, 4], [0, 4]], obstacles=[], start=[1.0, 1.0, 0.0],
                        goal=[ref.x[-1], ref.y[-1], ref.theta[-1]], vehicle=ROBOT)
    from parkmind.control.disturbances import Disturbances

    res = simulate_unicycle(scene, ref, UnicycleParams(), Disturbances(initial_offset=(0.0, 0.0, math.radians(60.0))))
    k = int(np.argmax(np.abs(res.x - res.x[0]) > 1e-3))  # first translation
    assert abs(math.degrees(res.theta[k] - res.theta[0])) > 35.0  # it turned before it moved
    assert res.status == "reached", res.message


def test_wall_collision_is_reported():
    ref = reference()
    scene = Scene.build(name="tight", workspace=[[0, 0], [2.3, 0], [2.3, 4], [0, 4]], obstacles=[],
                        start=[1.0, 1.0, 0.0], goal=[2.0, 1.0, 1.44], vehicle=ROBOT, check=False)
    res = simulate(scene, ref)
    assert res.status == "boundary" and res.collision is not None
