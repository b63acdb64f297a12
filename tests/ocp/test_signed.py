"""The signed-speed OCP: gear splitting, whole-task solves with a cusp, deadlines, bad input."""

import math
import time

import numpy as np
import pytest

from parkmind.deadline import deadline_remaining, solver_deadline
from parkmind.errors import UnsupportedPlatformError
from parkmind.ocp.budgeted import BudgetedIpopt
from parkmind.ocp.grounding import GOAL_HEADING_TOL, GOAL_RADIUS
from parkmind.ocp.model import simulate
from parkmind.ocp.sequential import initial_state
from parkmind.ocp.signed import (
    SignedOptions,
    choose_signed_n,
    gear_grounded,
    solve_signed,
    split_gears,
)
from parkmind.ocp.solvers import Ipopt
from parkmind.scene import Pose, Scene, vehicle_preset
from parkmind.search import HybridAStarOptions, plan_hybrid_astar
from parkmind.trajectory import Trajectory
from parkmind.validation import compute_metrics, validate

VEH = vehicle_preset("sedan")
SOLVER = BudgetedIpopt(max_iter=1000, max_wall_time=60.0)


@pytest.fixture(scope="module")
def lot():
    """An empty 30 x 14 m lot."""
    return Scene.build(name="lot", workspace=[[0, 0], [30, 0], [30, 14], [0, 14]], obstacles=[],
                       start=[20, 7, 0], goal=[12, 7, 0], vehicle=VEH)


@pytest.fixture(scope="module")
def bay():
    """A 2.6 m perpendicular bay between two blocks: pull past it, then reverse in."""
    return Scene.build(
        name="bay", workspace=[[0, 0], [22, 0], [22, 14], [0, 14]],
        obstacles=[[[4, 0], [8.7, 0], [8.7, 5], [4, 5]], [[11.3, 0], [16, 0], [16, 5], [11.3, 5]]],
        start=[3, 9, 0], goal=[10, 1.2, math.pi / 2], vehicle=VEH,
    )


def _knots(v0, a, dt=0.5, n=4):
    """A straight-line trajectory whose speed ramps linearly (constant ``a``) through zero."""
    U = np.tile([a, 0.0], (n, 1))
    X = simulate([0.0, 0.0, 0.0, v0, 0.0], U, dt, VEH.wheelbase, substeps=50)
    return Trajectory(t=np.arange(n + 1) * dt, x=X[:, 0], y=X[:, 1], theta=X[:, 2], v=X[:, 3], delta=X[:, 4],
                      a=np.append(U[:, 0], a), steer_rate=np.zeros(n + 1))


def test_split_gears_inserts_a_knot_at_the_zero_crossing():
    tr = _knots(0.6, -0.5)  # v = 0.6, 0.35, 0.1, -0.15, -0.4: crosses zero at t = 1.2 s
    out = split_gears(tr, VEH.wheelbase)
    assert len(out) == len(tr) + 1
    k = int(np.flatnonzero(out.segment == 1)[0])
    assert out.t[k] == pytest.approx(1.2) and out.v[k] == 0.0
    assert out.segment.tolist() == [0, 0, 0, 1, 1, 1]
    # the inserted knot lies on the motion: re-integrating from it reaches the next knot
    x = simulate([out.x[k], out.y[k], out.theta[k], out.v[k], out.delta[k]], [[out.a[k], 0.0]], out.t[k + 1] - out.t[k],
                 VEH.wheelbase, substeps=50)[-1]
    assert x[0] == pytest.approx(out.x[k + 1], abs=1e-9) and x[3] == pytest.approx(out.v[k + 1], abs=1e-12)
    assert out.x[k] == pytest.approx(0.36, abs=1e-9)  # 0.6 * 1.2 - 0.25 * 1.2^2


def test_split_gears_uses_a_stopped_knot_as_the_cusp():
    U = np.array([[-0.3, 0.0], [-0.3, 0.0], [-0.3, 0.0], [-0.3, 0.0]])
    X = simulate([0.0, 0.0, 0.0, 0.6, 0.0], U, 1.0, VEH.wheelbase, substeps=50)  # v = 0.6, 0.3, 0.0, -0.3, -0.6
    tr = Trajectory(t=np.arange(5.0), x=X[:, 0], y=X[:, 1], theta=X[:, 2], v=X[:, 3], delta=X[:, 4],
                    a=np.append(U[:, 0], -0.3), steer_rate=np.zeros(5))
    out = split_gears(tr, VEH.wheelbase)
    assert len(out) == 5 and out.segment.tolist() == [0, 0, 1, 1, 1]


def test_split_gears_keeps_a_single_gear_and_grounded_segments_validate(lot):
    tr = _knots(-0.2, -0.3, n=6)  # reverse all the way
    out = split_gears(tr, VEH.wheelbase)
    assert np.all(out.segment == 0)
    g = gear_grounded(lot, split_gears(_knots(0.6, -0.5), VEH.wheelbase))
    assert [s.mode for s in g] == ["forward", "reverse"] and g[-1].is_final and not g[0].is_final
    assert g[0].radius == 0.0 and g[0].anchor.x == pytest.approx(0.36, abs=1e-9)


def test_choose_signed_n_buckets_and_clamps():
    o = SignedOptions()
    assert choose_signed_n(1.0, 0.2, o) == 40
    assert choose_signed_n(21.0, 0.2, o) == 120  # 105 -> bucket 120
    assert choose_signed_n(1000.0, 0.2, o) == 300


def test_reverse_along_a_pose_path(lot):
    poses = np.column_stack([np.linspace(20, 12, 41), np.full(41, 7.0), np.zeros(41)])
    res = solve_signed(lot, initial_state(lot), None, poses, solver=SOLVER)
    assert res.success, res.diagnostics.summary
    assert len(res.grounded) == 1 and res.grounded[0].mode == "reverse"
    assert np.all(res.trajectory.v <= 1e-3)
    assert validate(lot, res.trajectory, res.grounded).ok


def test_whole_task_with_a_cusp_from_hybrid_astar(bay):
    ha = plan_hybrid_astar(bay, HybridAStarOptions(time_budget=5.0))
    assert ha.success and ha.gear_changes >= 1
    res = solve_signed(bay, initial_state(bay), None, ha.trajectory, solver=SOLVER, label="HA*")
    assert res.success, res.diagnostics.summary
    assert res.N >= 40 and res.gear_changes >= 1
    tr = res.trajectory
    end = Pose(tr.x[-1], tr.y[-1], tr.theta[-1])  # inside the goal region, at rest
    assert end.distance_to(bay.goal) <= GOAL_RADIUS + 1e-3 and end.heading_error(bay.goal) <= GOAL_HEADING_TOL + 1e-3
    assert tr.v[-1] == pytest.approx(0.0, abs=1e-6)
    report = validate(bay, tr, res.grounded)
    assert report.ok, report.summary()
    assert compute_metrics(tr, bay).gear_shifts == res.gear_changes
    d = res.to_dict()
    assert d["kind"] == "signed" and d["success"] and d["N"] == res.N


def test_a_passed_deadline_stops_the_solver_quickly(bay):
    poses = np.column_stack([np.linspace(3, 10, 30), np.linspace(9, 1.2, 30), np.full(30, -1.0)])
    t0 = time.perf_counter()
    with solver_deadline(time.perf_counter() - 1.0):
        assert deadline_remaining() < 0.0
        res = solve_signed(bay, initial_state(bay), None, poses, solver=SOLVER)
    assert not res.success and res.status == "max_iter"
    assert time.perf_counter() - t0 < 5.0
    assert deadline_remaining() == math.inf


def test_deadline_inside_a_solve_is_reported_as_a_limit(bay):
    poses = np.column_stack([np.linspace(3, 10, 30), np.linspace(9, 1.2, 30), np.full(30, -1.0)])
    solve_signed(bay, initial_state(bay), None, poses, solver=SOLVER, options=SignedOptions(max_tries=1))  # build once
    with solver_deadline(time.perf_counter() + 0.05):
        res = solve_signed(bay, initial_state(bay), None, poses, solver=SOLVER, options=SignedOptions(max_tries=1))
    tries = res.diagnostics.tries
    assert len(tries) == 1 and tries[0].build_time < 0.01  # the deadline is not part of the cached NLP
    if not res.success:
        assert res.status == "max_iter" or tries[0].solver_status == "User_Requested_Stop"


def test_budgeted_ipopt_has_its_own_cache_key():
    assert BudgetedIpopt().key() != Ipopt().key()
    assert BudgetedIpopt(max_iter=5).key() != BudgetedIpopt().key()
    assert "iteration_callback" in BudgetedIpopt().options()


def test_bad_input_raises(bay):
    with pytest.raises(ValueError, match="x_init"):
        solve_signed(bay, [0, 0, 0], None, np.zeros((5, 3)))
    with pytest.raises(ValueError, match="guess"):
        solve_signed(bay, initial_state(bay), None, np.zeros((1, 4)))
    robot = Scene.build(name="r", workspace=[[0, 0], [10, 0], [10, 10], [0, 10]], obstacles=[], start=[2, 2, 0],
                        goal=[8, 8, 0], vehicle=vehicle_preset("diffdrive"))
    with pytest.raises(UnsupportedPlatformError, match="does not support vehicle 'diffdrive'.*needs kinematics bicycle"):
        solve_signed(robot, initial_state(robot), None, np.array([[2, 2, 0], [8, 8, 0]]))
