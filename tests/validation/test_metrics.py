"""Planning-quality metrics on hand-computed trajectories."""

import math

import numpy as np
import pytest

from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset
from parkmind.trajectory import Trajectory
from parkmind.validation import compute_metrics
from parkmind.validation.metrics import DS_GRID, gear_shift_count, portions

SEDAN = vehicle_preset("sedan")
L = SEDAN.wheelbase


def scene_with_goal(goal, vehicle=SEDAN):
    return Scene.build(name="m", workspace=[[-50, -50], [50, -50], [50, 50], [-50, 50]], obstacles=[],
                       start=[0, 0, 0], goal=list(goal), vehicle=vehicle, check=False)


def traj_from(t, x, y, theta, v, delta):
    n = len(t)
    return Trajectory(t=np.asarray(t, float), x=np.asarray(x, float), y=np.asarray(y, float),
                      theta=np.asarray(theta, float), v=np.asarray(v, float), delta=np.asarray(delta, float),
                      a=np.zeros(n), steer_rate=np.zeros(n))


def test_straight_line():
    t = np.linspace(0.0, 10.0, 101)
    tr = traj_from(t, t, np.zeros_like(t), np.zeros_like(t), np.ones_like(t), np.zeros_like(t))
    m = compute_metrics(tr, scene_with_goal([10.03, 0.0, math.radians(2.0)]))
    assert m.gear_shifts == 0
    assert m.mean_abs_curvature == 0.0 and m.max_abs_dcurvature_ds == 0.0
    assert m.path_length == pytest.approx(10.0) and m.duration == pytest.approx(10.0)
    assert m.terminal_position_error == pytest.approx(0.03)
    assert m.terminal_heading_error_deg == pytest.approx(2.0)
    assert set(m.to_dict()) == {"gear_shifts", "mean_abs_curvature", "max_abs_dcurvature_ds", "terminal_position_error",
                                "terminal_heading_error_deg", "path_length", "duration", "in_place_rotation_deg"}


def test_constant_steering_arc():
    delta = 0.3
    kappa = math.tan(delta) / L
    s = np.linspace(0.0, 6.0, 301)
    th = kappa * s
    tr = traj_from(s, np.sin(th) / kappa, (1 - np.cos(th)) / kappa, th, np.ones_like(s), np.full_like(s, delta))
    m = compute_metrics(tr, scene_with_goal([tr.x[-1], tr.y[-1], th[-1]]))
    assert m.mean_abs_curvature == pytest.approx(kappa, rel=1e-12)
    assert m.max_abs_dcurvature_ds == pytest.approx(0.0, abs=1e-12)
    assert m.path_length == pytest.approx(6.0, rel=1e-6)  # chords of 2 cm on a 8.8 m radius
    assert m.terminal_position_error == pytest.approx(0.0, abs=1e-12)


def test_forward_then_reverse_is_one_gear_shift():
    # 0 -> 3 m forward, stop, 3 -> 1 m in reverse; a stationary knot at the cusp
    x = np.concatenate([np.linspace(0, 3, 31), [3.0], np.linspace(3, 1, 21)[1:]])
    v = np.concatenate([np.ones(30), [0.0, 0.0], -np.ones(20)])
    t = np.arange(len(x)) * 0.1
    tr = traj_from(t, x, 0 * x, 0 * x, v, 0 * x)
    m = compute_metrics(tr, scene_with_goal([1.0, 0.0, 0.0]))
    assert m.gear_shifts == 1
    assert m.path_length == pytest.approx(5.0)
    assert len(portions(tr.v)) == 2


def test_gear_shift_counting_rules():
    assert gear_shift_count([0, 1, 1, 0, -1, -1, 0, 1]) == 2
    assert gear_shift_count([0, 1, -0.005, 1]) == 0  # |v| below the threshold is standing still
    assert gear_shift_count([0, 0, 0]) == 0
    assert gear_shift_count([1, -1]) == 1  # a direct sign change between knots


def test_linear_curvature_ramp_has_exact_gradient():
    c = 0.05  # [1/m^2]: kappa = c s
    s = np.linspace(0.0, 8.0, 161)
    delta = np.arctan(L * c * s)
    th = 0.5 * c * s**2
    # positions only define s: use the straight chord along x so that s is exact
    tr = traj_from(s, s, 0 * s, th, np.ones_like(s), delta)
    m = compute_metrics(tr, scene_with_goal([8.0, 0.0, th[-1]]))
    assert m.max_abs_dcurvature_ds == pytest.approx(c, rel=1e-9)
    assert m.mean_abs_curvature == pytest.approx(c * 8.0 / 2.0, rel=1e-9)  # mean of c s over [0, 8]


def test_steering_rate_ramp_at_constant_speed():
    # delta = w t at v = 1: dkappa/ds = w / (v L cos^2 delta), largest at the end
    w, v, T = 0.2, 1.0, 2.0
    t = np.linspace(0.0, T, 201)
    delta = w * t
    tr = traj_from(t, v * t, 0 * t, 0 * t, np.full_like(t, v), delta)
    m = compute_metrics(tr, scene_with_goal([2.0, 0.0, 0.0]))
    expected_end = w / (v * L * math.cos(w * T) ** 2)
    # the last one-sided difference approximates the slope half a grid step before the end
    expected = w / (v * L * math.cos(w * (T - 0.5 * DS_GRID / v)) ** 2)
    assert m.max_abs_dcurvature_ds == pytest.approx(expected, rel=1e-3)
    assert m.max_abs_dcurvature_ds < expected_end


def test_dry_steering_at_a_cusp_is_not_a_curvature_gradient():
    # forward straight, stop, steer to 0.4 rad while standing, reverse on the arc
    x1 = np.linspace(0, 2, 21)
    kappa = math.tan(0.4) / L
    s2 = np.linspace(0, 1, 11)[1:]
    x = np.concatenate([x1, [2.0, 2.0], 2 - np.sin(kappa * s2) / kappa])
    y = np.concatenate([0 * x1, [0.0, 0.0], -(1 - np.cos(kappa * s2)) / kappa])
    th = np.concatenate([0 * x1, [0.0, 0.0], kappa * s2])
    v = np.concatenate([np.ones(20), [0.0, 0.0, 0.0], -np.ones(10)])
    delta = np.concatenate([0 * x1, [0.2, 0.4], np.full(10, 0.4)])
    t = np.arange(len(x)) * 0.1
    m = compute_metrics(traj_from(t, x, y, th, v, delta), scene_with_goal([x[-1], y[-1], th[-1]]))
    assert m.gear_shifts == 1
    assert m.max_abs_dcurvature_ds == pytest.approx(0.0, abs=1e-9)
    assert m.mean_abs_curvature == pytest.approx(kappa * 1.0 / 3.0, rel=1e-3)  # 1 m of 3 m on the arc


def test_short_portion_and_single_knot():
    tr = traj_from([0, 0.1], [0, 0.05], [0, 0], [0, 0], [0.5, 0.5], [0.0, 0.3])
    m = compute_metrics(tr, scene_with_goal([0.05, 0, 0]))
    assert m.max_abs_dcurvature_ds == 0.0  # shorter than the 0.10 m grid
    one = traj_from([0.0], [0.0], [0.0], [0.0], [0.0], [0.0])
    assert compute_metrics(one, scene_with_goal([0, 0, 0])).path_length == 0.0


def test_diffdrive_uses_heading_curvature():
    robot = vehicle_preset("diffdrive")
    kappa = 0.5
    s = np.linspace(0.0, 2.0, 41)
    th = kappa * s
    tr = traj_from(s, np.sin(th) / kappa, (1 - np.cos(th)) / kappa, th, np.ones_like(s), 0 * s)
    m = compute_metrics(tr, scene_with_goal([tr.x[-1], tr.y[-1], th[-1]], vehicle=robot))
    assert m.mean_abs_curvature == pytest.approx(kappa, rel=1e-3)  # dtheta over chord length
    assert m.max_abs_dcurvature_ds == pytest.approx(0.0, abs=1e-6)
    with pytest.raises(ValueError):
        compute_metrics(tr, scene_with_goal([0, 0, 0]), source="bogus")
