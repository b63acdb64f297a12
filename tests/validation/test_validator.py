"""Validator: each failure produces the right error kind and segment index; valid trajectories pass."""

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from parkmind.ocp.grounding import ground_plan
from parkmind.plan.types import GroundedSegment, ManeuverPlan, PlanSegment
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset
from parkmind.trajectory import Trajectory
from parkmind.validation import ValidationOptions, validate

SEDAN = vehicle_preset("sedan")
WS = [[0, 0], [40, 0], [40, 14], [0, 14]]
START = (5.0, 4.0, 0.0)
DT = 0.2  # [s]


def _rhs(_t, z, a, w, L):
    x, y, th, v, d = z
    return [v * math.cos(th), v * math.sin(th), v * math.tan(d) / L, a, w]


def rollout(pieces, x0=START, dt=DT, wheelbase=SEDAN.wheelbase):
    """Accurate (scipy, rtol 1e-10) simulation of ``pieces = [(segment, steps, a, steer_rate), ...]``;
    the shared knot between segments carries the later segment's label and controls."""
    z = np.array([*x0, 0.0, 0.0])
    rows, acc, rate, seg, t = [z], [], [], [], [0.0]
    for label, steps, a, w in pieces:
        for _ in range(steps):
            sol = solve_ivp(_rhs, (0.0, dt), z, args=(a, w, wheelbase), rtol=1e-10, atol=1e-12)
            z = sol.y[:, -1]
            rows.append(z)
            acc.append(a)
            rate.append(w)
            seg.append(label)
            t.append(t[-1] + dt)
    rows = np.array(rows)
    acc.append(acc[-1])
    rate.append(rate[-1])
    seg.append(seg[-1])
    return Trajectory(t=np.array(t), x=rows[:, 0], y=rows[:, 1], theta=rows[:, 2], v=rows[:, 3], delta=rows[:, 4],
                      a=np.array(acc), steer_rate=np.array(rate), segment=np.array(seg))


# forward with a left steer ramp (accelerate, cruise, brake), then reverse straight back a bit
PIECES = [(0, 10, 0.5, 0.2), (0, 10, 0.0, 0.0), (0, 10, -0.5, -0.2),
          (1, 10, -0.4, 0.0), (1, 10, 0.4, 0.0)]


def make_case(vehicle=SEDAN, obstacles=(), goal_shift=(0.0, 0.0, 0.0), anchor_shift=(0.0, 0.0, 0.0), pieces=PIECES,
              modes=("forward", "reverse")):
    traj = rollout(pieces, wheelbase=vehicle.wheelbase)
    end = traj.poses[-1]
    goal = [end[0] + goal_shift[0], end[1] + goal_shift[1], end[2] + goal_shift[2]]
    scene = Scene.build(name="t", workspace=WS, obstacles=list(obstacles), start=list(START), goal=goal,
                        vehicle=vehicle, check=False)
    b = int(np.flatnonzero(np.diff(traj.segment))[0]) + 1  # shared knot
    mid = traj.poses[b] + np.array(anchor_shift)
    plan = ManeuverPlan((PlanSegment(Pose(*mid), modes[0], "stage"), PlanSegment(scene.goal, modes[1], "park")))
    return scene, traj, ground_plan(plan, scene)


def kinds(report):
    return sorted({(e.kind, e.segment) for e in report.errors})


def test_valid_trajectory_passes():
    scene, traj, grounded = make_case()
    report = validate(scene, traj, grounded)
    assert report.ok, report.summary()
    assert report.errors == [] and report.status == "valid"
    assert report.n_sweep_samples > len(traj)


def test_duplicated_boundary_knots_pass_and_a_jump_is_a_continuity_error():
    scene, traj, grounded = make_case()
    b = int(np.flatnonzero(np.diff(traj.segment))[0]) + 1
    d = traj.to_dict()
    for name in d:
        d[name].insert(b, d[name][b])  # knot b twice: end of segment 0 ...
    d["segment"][b] = 0
    d["a"][b] = d["a"][b - 1]
    d["steer_rate"][b] = d["steer_rate"][b - 1]
    dup = Trajectory.from_dict(d)
    assert validate(scene, dup, grounded).ok
    d["delta"][b + 1] += 0.01  # ... and the start of segment 1 steers differently
    for k in range(b + 2, len(d["delta"])):
        d["delta"][k] += 0.01
    report = validate(scene, Trajectory.from_dict(d), grounded)
    assert ("continuity", 1) in kinds(report)
    assert all(e.kind != "dynamics" for e in report.errors)
    err = next(e for e in report.errors if e.kind == "continuity")
    assert err.time == pytest.approx(dup.t[b]) and "steering [rad] 0.01" in err.message


def test_corner_cut_between_knots_is_caught():
    # straight drive along y = 4 at 2 m/s with knots 5 m apart (longer than the 4.5 m car): a triangle
    # tip pokes 5 cm into the swept band in the 0.5 m gap between two knot footprints
    n = 6
    t = np.arange(n) * 2.5
    x = 5.0 + 2.0 * t
    traj = Trajectory(t=t, x=x, y=np.full(n, 4.0), theta=np.zeros(n), v=np.full(n, 2.0), delta=np.zeros(n),
                      a=np.zeros(n), steer_rate=np.zeros(n), segment=np.zeros(n, dtype=int))
    top = 4.0 + SEDAN.half_width
    tip_x = x[3] + (SEDAN.length - SEDAN.rear_overhang) + 0.25  # 0.25 m beyond the front bumper at knot 3
    tri = [[tip_x, top - 0.05], [tip_x + 0.6, top + 1.0], [tip_x - 0.6, top + 1.0]]
    scene = Scene.build(name="t", workspace=WS, obstacles=[tri], start=[5, 4, 0], goal=[x[-1], 4, 0],
                        vehicle=SEDAN, check=False)
    for k in range(n):
        assert scene.pose_violations(Pose(x[k], 4.0, 0.0)) == []  # every knot is collision-free
    grounded = ground_plan(ManeuverPlan((PlanSegment(scene.goal, "forward", "go"),)), scene)
    report = validate(scene, traj, grounded)
    assert kinds(report) == [("collision", 0)]
    (err,) = report.errors
    assert err.obstacle == 0
    assert t[3] < err.time < t[4]
    assert err.amount == pytest.approx(0.05, abs=1e-6)  # exact penetration depth of the tip


def test_collision_depth_and_first_contact():
    # obstacle corner 0.3 m into the path of the left side during the cruise of segment 0
    traj = rollout([(0, 20, 0.5, 0.0), (1, 20, -0.5, 0.0)])
    top = START[1] + SEDAN.half_width
    box = [[12, top - 0.3], [13, top - 0.3], [13, top + 1], [12, top + 1]]
    scene = Scene.build(name="t", workspace=WS, obstacles=[box], start=list(START), goal=list(traj.poses[-1]),
                        vehicle=SEDAN, check=False)
    plan = ManeuverPlan((PlanSegment(Pose(*traj.poses[20]), "forward", ""), PlanSegment(scene.goal, "forward", "")))
    report = validate(scene, traj, ground_plan(plan, scene))
    assert ("collision", 0) in kinds(report)
    err = next(e for e in report.errors if e.kind == "collision" and e.segment == 0)
    assert err.obstacle == 0 and err.amount == pytest.approx(0.3, abs=1e-6)
    # first contact: front bumper reaches x = 12, i.e. x_ref = 12 - 3.6 = 8.4 -> s = 3.4 m = 0.25 t^2
    assert err.time == pytest.approx(math.sqrt(3.4 / 0.25), abs=0.01)
    assert err.pose[0] == pytest.approx(8.4, abs=0.02)


def test_boundary_violation_names_the_edge():
    traj = rollout([(0, 20, 0.5, 0.0)], x0=(33.0, 4.0, 0.0))  # 4 m in 4 s: the front bumper ends at 40.6
    scene = Scene.build(name="t", workspace=WS, obstacles=[], start=[33, 4, 0], goal=list(traj.poses[-1]),
                        vehicle=SEDAN, check=False)
    grounded = ground_plan(ManeuverPlan((PlanSegment(scene.goal, "forward", ""),)), scene)
    report = validate(scene, traj, grounded)
    assert kinds(report) == [("boundary", 0)]
    err = report.errors[0]
    assert err.obstacle == 1  # edge from (40, 0) to (40, 14)
    front = err.pose[0] + SEDAN.length - SEDAN.rear_overhang
    assert front == pytest.approx(40.0, abs=0.03)
    assert err.amount == pytest.approx(traj.x[-1] + 3.6 - 40.0, abs=1e-6)


def test_terminal_region_miss():
    scene, traj, grounded = make_case(anchor_shift=(0.0, 0.8, 0.0))
    report = validate(scene, traj, grounded)
    assert kinds(report) == [("terminal_region", 0)]
    err = report.errors[0]
    assert err.amount == pytest.approx(0.8 - grounded[0].radius, abs=1e-6)
    scene, traj, grounded = make_case(anchor_shift=(0.0, 0.0, 0.3))
    assert kinds(validate(scene, traj, grounded)) == [("terminal_region", 0)]


def test_goal_misses():
    scene, traj, grounded = make_case(goal_shift=(0.2, 0.0, 0.0))
    report = validate(scene, traj, grounded)
    assert kinds(report) == [("goal_position", 1)]
    assert report.errors[0].amount == pytest.approx(0.15, abs=1e-9)
    scene, traj, grounded = make_case(goal_shift=(0.0, 0.0, math.radians(3.0)))
    assert kinds(validate(scene, traj, grounded)) == [("goal_heading", 1)]
    scene, traj, grounded = make_case(goal_shift=(0.03, 0.0, math.radians(0.8)))  # within 0.05 m / 1 deg
    assert validate(scene, traj, grounded).ok


@pytest.mark.parametrize(
    "change, kind, segment",
    [
        ({"max_speed": 0.8}, "speed_limit", 0),  # segment 0 peaks at 1.0 m/s, segment 1 at 0.8
        ({"max_accel": 0.45}, "accel_limit", 0),  # |a| = 0.5 in segment 0, 0.4 in segment 1
        ({"min_turning_radius": 2.7 / math.tan(0.3)}, "steer_limit", 0),  # delta peaks at 0.4 rad
        ({"max_steer_rate": 0.15}, "steer_rate_limit", 0),  # |steer_rate| = 0.2 in segment 0
    ],
)
def test_limit_violations(change, kind, segment):
    vehicle = dataclasses.replace(SEDAN, **change)
    scene, traj, grounded = make_case(vehicle=vehicle)
    report = validate(scene, traj, grounded)
    assert kinds(report) == [(kind, segment)]
    assert report.errors[0].amount > 0.0


def test_speed_limit_in_second_segment():
    scene, traj, grounded = make_case(vehicle=dataclasses.replace(SEDAN, max_speed=0.7))
    assert kinds(validate(scene, traj, grounded)) == [("speed_limit", 0), ("speed_limit", 1)]


def test_wrong_mode():
    scene, traj, grounded = make_case(modes=("forward", "forward"))
    report = validate(scene, traj, grounded)
    assert kinds(report) == [("mode", 1)]
    assert report.errors[0].amount == pytest.approx(0.8, abs=1e-6)  # reverse speed 0.8 m/s


def test_dynamics_inconsistency():
    scene, traj, grounded = make_case()
    d = traj.to_dict()
    d["y"][35] += 0.05  # a knot of segment 1 off the integrated path
    report = validate(scene, Trajectory.from_dict(d), grounded)
    assert kinds(report) == [("dynamics", 1)]
    err = report.errors[0]
    assert err.time == pytest.approx(traj.t[34]) or err.time == pytest.approx(traj.t[35])
    d = traj.to_dict()
    d["a"][5] = 0.0  # the stored control does not produce the next knot
    assert kinds(validate(scene, Trajectory.from_dict(d), grounded)) == [("dynamics", 0)]


def test_time_must_increase():
    scene, traj, grounded = make_case()
    d = traj.to_dict()
    d["t"][12] = d["t"][11]
    assert ("dynamics", 0) in kinds(validate(scene, Trajectory.from_dict(d), grounded))


def test_nonfinite_stops_everything_else():
    scene, traj, grounded = make_case()
    d = traj.to_dict()
    d["v"][7] = float("nan")
    report = validate(scene, Trajectory.from_dict(d), grounded)
    assert kinds(report) == [("nonfinite", 0)] and "knot 7" in report.errors[0].message


def test_start_and_label_structure():
    scene, traj, grounded = make_case()
    moved = dataclasses.replace(scene, start=Pose(START[0] - 0.1, START[1], 0.0))
    assert ("continuity", 0) in kinds(validate(moved, traj, grounded))
    extra = grounded + (dataclasses.replace(grounded[-1], index=2),)
    report = validate(scene, traj, extra)
    assert kinds(report) == [("continuity", None)] and "0..2" in report.errors[0].message


def test_report_serialises_with_world_origin():
    scene, traj, grounded = make_case(goal_shift=(0.2, 0.0, 0.0))
    d = validate(scene, traj, grounded).to_dict(origin=(100.0, 0.0))
    json.dumps(d)
    assert d["ok"] is False and d["errors"][0]["kind"] == "goal_position"
    assert d["errors"][0]["pose"][0] == pytest.approx(100.0 + traj.x[-1])


def test_options_are_validated():
    with pytest.raises(ValueError):
        ValidationOptions(sweep_spacing=0.0)
    with pytest.raises(ValueError):
        ValidationOptions(goal_position_tol=-1.0)
    with pytest.raises(TypeError):
        ValidationOptions(goal_tol=0.1)


def test_diffdrive_turn_in_place_and_yaw_rate_limit():
    robot = vehicle_preset("diffdrive")
    n = 21
    t = np.linspace(0.0, 2.0, n)
    theta = np.linspace(0.0, 1.0, n)  # 0.5 rad/s in place
    traj = Trajectory(t=t, x=np.full(n, 2.0), y=np.full(n, 2.0), theta=theta, v=np.zeros(n), omega=np.full(n, 0.5),
                      a=np.zeros(n), yaw_accel=np.zeros(n), kinematics="diffdrive")
    scene = Scene.build(name="r", workspace=[[0, 0], [5, 0], [5, 5], [0, 5]], obstacles=[], start=[2, 2, 0],
                        goal=[2, 2, 1.0], vehicle=robot, check=False)
    grounded = ground_plan(ManeuverPlan((PlanSegment(scene.goal, "forward", "turn"),)), scene)
    assert validate(scene, traj, grounded).ok
    slow = dataclasses.replace(scene, vehicle=dataclasses.replace(robot, max_yaw_rate=0.4))
    assert kinds(validate(slow, traj, grounded)) == [("yaw_rate_limit", 0)]


def test_grounded_segment_without_soft_constraints_uses_slack_only():
    scene, traj, grounded = make_case(anchor_shift=(0.0005, 0.0, 0.0))
    hard = (dataclasses.replace(grounded[0], radius=0.0, heading_tol=0.0),) + grounded[1:]
    assert validate(scene, traj, hard).ok  # within the 1 mm numerical slack
    far = (GroundedSegment(0, Pose(traj.x[30] + 0.01, traj.y[30], traj.theta[30]), "forward", "", None, 0.0, 0.0,
                           1000.0, 2000.0, False),) + grounded[1:]
    assert kinds(validate(scene, traj, far)) == [("terminal_region", 0)]


def test_concatenated_segment_results_validate():
    whole = rollout(PIECES)
    b = int(np.flatnonzero(np.diff(whole.segment))[0]) + 1
    d = whole.to_dict()
    part0 = {k: v[: b + 1] for k, v in d.items()}
    part1 = {k: v[b:] for k, v in d.items()}
    part0["segment"] = [0] * (b + 1)  # as a segment OCP returns it: one label, last control repeated,
    part1["t"] = [t - part1["t"][0] for t in part1["t"]]  # time from 0
    part0["a"][-1], part0["steer_rate"][-1] = part0["a"][-2], part0["steer_rate"][-2]
    joined = Trajectory.concatenate([Trajectory.from_dict(part0), Trajectory.from_dict(part1)])
    scene, _, grounded = make_case()
    report = validate(scene, joined, grounded)
    assert report.ok, report.summary()
