"""Initial guesses of models that turn in place: rotate-translate-rotate and Hermite."""

import math

import numpy as np
import pytest

from parkmind.ocp import guesses
from parkmind.ocp.guess_inplace import inplace_knot_guess, rtr_poses
from parkmind.scene import Scene, vehicle_preset

ROBOT = vehicle_preset("diffdrive")


def room(start, goal):
    return Scene.build(name="room", workspace=[[0, 0], [5, 0], [5, 5], [0, 5]], obstacles=[], start=start, goal=goal,
                       vehicle=ROBOT)


def test_rtr_rotates_translates_rotates():
    poses = rtr_poses([1.0, 1.0, 0.0], [1.0, 3.0, math.pi], +1)
    moving = np.hypot(*np.diff(poses[:, :2], axis=0).T) > 1e-12
    turning = np.abs(np.diff(poses[:, 2])) > 1e-12
    assert not np.any(moving & turning)  # never both at once
    assert poses[np.argmax(moving), 2] == pytest.approx(math.pi / 2)  # faces the anchor before moving
    assert poses[-1, 2] == pytest.approx(math.pi)
    back = rtr_poses([1.0, 1.0, 0.0], [3.0, 1.0, 0.0], -1)
    heading = back[np.argmax(np.hypot(*np.diff(back[:, :2], axis=0).T) > 1e-12), 2]
    assert math.cos(heading) == pytest.approx(-1.0)  # faces away from the anchor: it backs up


def test_candidates_and_knots_in_the_unicycle_layout():
    scene = room([1.0, 1.0, 0.0], [3.0, 3.0, math.pi / 2])
    cands = guesses.candidates(scene, [1.0, 1.0, 0.0], [3.0, 3.0, math.pi / 2], +1)
    assert {c.kind for c in cands} == {"rotate-translate-rotate", "hermite-inplace"}
    k = guesses.knots(cands[0], 30, np.array([1.0, 1.0, 0.0, 0.0, 0.0]), ROBOT, 1.0, 0.4)
    assert k.X.shape == (31, 5) and k.U.shape == (30, 2)
    assert np.all(k.X[:, 3] >= -1e-12)  # forward: v >= 0
    assert np.max(np.abs(k.X[:, 4])) <= ROBOT.max_yaw_rate and np.max(np.abs(k.X[:, 3])) <= ROBOT.max_speed
    assert k.X[-1, 3] == 0.0 and k.X[-1, 4] == 0.0


def test_pure_rotation_guess():
    scene = room([2.0, 2.0, 0.0], [2.0, 2.0, 2.0])
    (cand,) = guesses.candidates(scene, [2.0, 2.0, 0.0], [2.0, 2.0, 2.0], +1)
    k = inplace_knot_guess(cand, 20, np.zeros(5) + [2.0, 2.0, 0.0, 0.0, 0.0], ROBOT, 1.0, 0.4)
    assert np.allclose(k.X[:, :2], 2.0) and k.X[-1, 2] == pytest.approx(2.0) and np.all(k.X[:, 3] == 0.0)
