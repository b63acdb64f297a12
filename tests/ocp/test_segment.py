"""End-to-end segment OCPs: forward / reverse / final segments, failures with diagnoses, solver swap."""

import dataclasses
import json
import math

import numpy as np
import pytest

from parkmind.geometry.clearance import clearances
from parkmind.ocp import CasadiSolver, Ipopt, MultipleShooting, SegmentOptions, solve_segment
from parkmind.ocp.guess import path_candidates
from parkmind.ocp.model import simulate
from parkmind.plan.types import GroundedSegment
from parkmind.scene import Pose, Scene, vehicle_preset
from parkmind.scene.pose import wrap_angle
from parkmind.validation import validate

VEH = vehicle_preset("sedan")
D_SAFE = 0.05  # [m]


def grounded(anchor, mode, *, final=False, radius=0.3, heading_tol=0.1, index=0):
    return GroundedSegment(
        index=index, anchor=Pose(*anchor), mode=mode, rationale="test", rho=None if final else 1.0,
        radius=0.0 if final else radius, heading_tol=0.0 if final else heading_tol,
        w_pos=1000.0 if final else 200.0, w_theta=2000.0 if final else 400.0, is_final=final,
    )


@pytest.fixture(scope="module")
def bay():
    """A 2.6 m perpendicular bay between two blocks in a 22 x 14 m lot."""
    return Scene.build(
        name="bay", workspace=[[0, 0], [22, 0], [22, 14], [0, 14]],
        obstacles=[[[4, 0], [8.7, 0], [8.7, 5], [4, 5]], [[11.3, 0], [16, 0], [16, 5], [11.3, 5]]],
        start=[3, 9, 0], goal=[10, 1.2, math.pi / 2], vehicle=VEH,
    )


STAGING = np.array([15.5, 9.5, 0.3, 0.0, 0.24])  # stopped, wheels turned


def assert_feasible(scene, x_init, seg, res):
    tr = res.trajectory
    assert res.success and res.status == "solved", res.diagnostics.summary
    assert np.all(tr.segment == seg.index)
    np.testing.assert_allclose([tr.x[0], tr.y[0], tr.theta[0], tr.v[0], tr.delta[0]], x_init, atol=1e-9)
    # terminal region and stop
    pos = math.hypot(tr.x[-1] - seg.anchor.x, tr.y[-1] - seg.anchor.y)
    head = abs(wrap_angle(tr.theta[-1] - seg.anchor.theta))
    assert pos <= seg.radius + 1e-3 and head <= seg.heading_tol + 1e-3
    assert abs(tr.v[-1]) <= 1e-6
    # gear, limits, travel per interval (bounds the motion between knots)
    assert np.all(seg.direction * tr.v >= -1e-6)
    dt = tr.t[1] - tr.t[0]
    assert np.max(np.abs(tr.v)) * dt <= SegmentOptions().resolved(VEH).max_step * 1.25 + 1e-6
    assert np.max(np.abs(tr.delta)) <= VEH.max_steer + 1e-6
    assert np.max(np.abs(tr.steer_rate)) <= VEH.max_steer_rate + 1e-6
    assert np.max(np.abs(tr.a)) <= VEH.max_accel + 1e-6
    assert np.max(np.abs(tr.v)) <= VEH.max_speed + 1e-6
    # the knots obey the dynamics: a fine re-simulation of the controls stays on them
    controls = np.column_stack([tr.a, tr.steer_rate])[:-1]
    fine = simulate(x_init, np.repeat(controls, 8, axis=0), dt / 8, VEH.wheelbase)[::8]
    assert np.max(np.abs(fine[:, :2] - np.column_stack([tr.x, tr.y]))) < 2e-3
    # independent full-footprint clearance (geometry.clearance), knots and a dense sweep
    assert np.min(clearances(scene, tr.poses[1:])) >= D_SAFE - 2e-3
    dense = simulate(x_init, np.repeat(controls, 10, axis=0), dt / 10, VEH.wheelbase)
    assert np.min(clearances(scene, dense[:, :3])) >= 0.0


def test_forward_intermediate_segment_solves(bay):
    x_init = np.array([3.0, 9.0, 0.0, 0.0, 0.0])
    seg = grounded((15.5, 9.5, 0.3), "forward")
    res = solve_segment(bay, x_init, seg)
    assert_feasible(bay, x_init, seg, res)
    assert res.solver_status == "Solve_Succeeded" and res.iterations > 0 and res.solve_time > 0


def test_reverse_into_a_tight_bay_needs_the_footprint_constraints(bay):
    seg = grounded((10.0, 1.2, math.pi / 2), "reverse", final=True, index=1)
    guesses = path_candidates(bay, STAGING[:3], seg.anchor.as_array(), -1)
    assert min(g.collision for g in guesses) > 1.0  # every Dubins guess scrapes the parked blocks
    res = solve_segment(bay, STAGING, seg)
    assert_feasible(bay, STAGING, seg, res)
    tr = res.trajectory
    np.testing.assert_allclose([tr.x[-1], tr.y[-1], tr.theta[-1]], [10.0, 1.2, math.pi / 2], atol=1e-6)  # exactly p_g
    # active, and conservative by no more than the documented inter-knot hull budget
    budget = SegmentOptions().inter_knot_budget
    assert D_SAFE - 3e-3 <= res.diagnostics.min_clearance <= D_SAFE + budget
    assert res.diagnostics.max_slack < 1e-3


def test_slightly_colliding_anchor_is_adjusted_within_the_terminal_region(bay):
    seg = grounded((10.45, 2.0, math.pi / 2), "reverse")  # 0.075 m into the right block
    res = solve_segment(bay, STAGING, seg)
    assert_feasible(bay, STAGING, seg, res)
    assert res.diagnostics.anchor_violations  # the nominal anchor was reported as not free


def test_heading_window_is_unwrapped_from_the_start_heading(bay):
    x_init = np.array([3.0, 9.0, 2 * math.pi, 0.0, 0.0])  # same pose, heading + 2 pi
    seg = grounded((15.5, 9.5, 0.3), "forward")
    res = solve_segment(bay, x_init, seg)
    assert res.success
    assert res.trajectory.theta[-1] == pytest.approx(2 * math.pi + 0.3, abs=0.11)  # no spurious full turn


def test_anchor_inside_an_obstacle_fails_naming_it(bay):
    seg = grounded((13.5, 2.5, math.pi / 2), "forward")  # deep inside obstacles[1]
    res = solve_segment(bay, np.array([3.0, 9.0, 0.0, 0.0, 0.0]), seg)
    assert not res.success and res.status == "collision"
    worst = res.diagnostics.worst
    assert worst.kind == "obstacle" and worst.obstacle == 1 and worst.amount > 0.5
    assert "obstacles[1]" in res.diagnostics.summary
    assert not res.diagnostics.terminal_reached
    json.dumps(res.to_dict(origin=bay.origin))  # JSON-ready


def test_anchor_outside_the_workspace_fails_naming_the_edge(bay):
    seg = grounded((21.5, 9.0, 0.0), "forward")  # front bumper 3.1 m beyond the east wall (edge 1)
    res = solve_segment(bay, np.array([3.0, 9.0, 0.0, 0.0, 0.0]), seg)
    assert res.status == "collision"
    assert res.diagnostics.worst.kind == "boundary" and res.diagnostics.worst.edge == 1


def test_blocked_corridor_reports_the_blocking_obstacle_from_the_solved_iterate():
    scene = Scene.build(
        name="wall", workspace=[[0, 0], [24, 0], [24, 5], [0, 5]],
        obstacles=[[[10, 0], [10.5, 0], [10.5, 5], [10, 5]]], start=[3, 2.5, 0], goal=[18, 2.5, 0], vehicle=VEH,
    )
    seg = grounded((18.0, 2.5, 0.0), "forward", final=True, index=3)
    res = solve_segment(scene, np.array([3.0, 2.5, 0.0, 0.0, 0.0]), seg, SegmentOptions(max_tries=1))
    assert res.status == "collision" and res.solver_status != "not_solved"
    worst = res.diagnostics.worst
    assert worst.kind == "obstacle" and worst.obstacle == 0 and worst.clearance < 0 and worst.step is not None
    d = res.to_dict()
    assert d["diagnostics"]["worst"]["obstacle"] == 0 and len(d["diagnostics"]["tries"]) == 1


def test_solver_and_transcription_objects_can_be_swapped(bay):
    x_init = np.array([3.0, 9.0, 0.0, 0.0, 0.0])
    seg = grounded((12.0, 9.3, 0.1), "forward")
    sqp = CasadiSolver(
        "sqpmethod",
        {"qpsol": "qrqp", "qpsol_options": {"print_iter": False, "print_header": False, "error_on_fail": False},
         "print_iteration": False, "print_header": False, "print_status": False, "max_iter": 100},
    )
    res = solve_segment(bay, x_init, seg, transcription=MultipleShooting(N=20), solver=sqp)
    assert res.success, res.diagnostics.summary
    assert len(res.trajectory) == 21
    ipopt = solve_segment(bay, x_init, seg, transcription=MultipleShooting(N=20), solver=Ipopt())
    assert ipopt.success
    np.testing.assert_allclose(res.trajectory.x[-1], ipopt.trajectory.x[-1], atol=0.05)  # same local optimum
    starved = solve_segment(bay, x_init, seg, SegmentOptions(max_tries=1), solver=Ipopt(max_iter=2))
    assert starved.status == "max_iter" and starved.solver_status == "Maximum_Iterations_Exceeded"
    assert starved.diagnostics.worst is not None


def test_bad_inputs_raise_domain_errors(bay):
    seg = grounded((12.0, 9.3, 0.1), "forward")
    with pytest.raises(ValueError, match="x_init"):
        solve_segment(bay, np.zeros(3), seg)
    with pytest.raises(ValueError, match=r"x_init must be 5 finite numbers \[x, y, theta, v, delta\]"):
        solve_segment(bay, np.zeros(6), seg)


def test_solution_passes_the_independent_validator(bay):
    seg = grounded((10.0, 1.2, math.pi / 2), "reverse", final=True, index=0)
    res = solve_segment(bay, STAGING, seg)
    assert res.success
    sub = dataclasses.replace(bay, start=Pose(*STAGING[:3]), goal=seg.anchor)  # the segment as a task
    report = validate(sub, res.trajectory, (seg,))
    assert report.ok, report.summary()  # exact continuous sweep, dynamics, limits, terminal pose


def test_start_closer_than_d_safe_keeps_at_least_its_own_clearance():
    scene = Scene.build(
        name="kerb", workspace=[[0, 0], [30, 0], [30, 10], [0, 10]],
        obstacles=[[[2, 0], [12, 0], [12, 4.055], [2, 4.055]]],  # 0.02 m below the car's right side
        start=[3, 5, 0], goal=[20, 6, 0], vehicle=VEH,
    )
    x_init = np.array([3.0, 5.0, 0.0, 0.0, 0.0])
    # turning away early would swing the rear bumper into the kerb: drive along it, then pull out
    seg = grounded((20.0, 6.0, 0.0), "forward")
    res = solve_segment(scene, x_init, seg)
    assert res.success and res.status == "solved", res.diagnostics.summary
    tr = res.trajectory
    cl = clearances(scene, tr.poses)
    assert cl[0] == pytest.approx(0.02, abs=1e-9) and np.min(cl) >= 0.02 - 1e-3
    rear_x = tr.x - VEH.rear_overhang * np.cos(tr.theta)
    assert np.max(np.abs(tr.y[rear_x < 10.0] - 5.0)) < 0.05  # hugs the kerb until the rear is almost past
    assert np.max(np.abs(tr.theta[rear_x < 10.0])) < 0.05


def test_other_vehicle_geometry_uses_the_same_machinery():
    tp = vehicle_preset("tpcap")
    scene = Scene.build(
        name="tp", workspace=[[0, 0], [24, 0], [24, 12], [0, 12]], obstacles=[[[9, 0], [13, 0], [13, 4.5], [9, 4.5]]],
        start=[3, 7, 0], goal=[20, 7, 0], vehicle=tp,
    )
    x_init = np.array([3.0, 7.0, 0.0, 0.0, 0.0])
    seg = grounded((12.0, 8.0, 0.3), "forward")
    res = solve_segment(scene, x_init, seg)
    assert res.success, res.diagnostics.summary
    dt = res.trajectory.t[1] - res.trajectory.t[0]
    assert np.max(np.abs(res.trajectory.v)) * dt <= SegmentOptions().resolved(tp).max_step * 1.25 + 1e-6
    assert np.max(np.abs(res.trajectory.delta)) <= tp.max_steer + 1e-6
