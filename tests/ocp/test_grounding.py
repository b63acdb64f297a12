"""Anchor grounding (Algorithm 1): hand-computed rho / r / w_pos, final segment, ablation switch."""

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from parkmind.bench.certify import certificate_trajectory, load_certificate
from parkmind.ocp.grounding import (
    GOAL_HEADING_TOL,
    GOAL_RADIUS,
    GroundingParams,
    ground_plan,
    in_terminal_region,
    position_weight,
    terminal_region_dict,
    tolerance_radius,
)
from parkmind.ocp.segment import solve_segment
from parkmind.plan.types import GroundedSegment, ManeuverPlan, PlanSegment
from parkmind.scene.builtin import builtin_scene
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset
from parkmind.validation import ValidationOptions

SEDAN = vehicle_preset("sedan")  # half width 0.925 m
P = GroundingParams()


def wall_scene(gap):
    """Anchor (10, 5, 0) with a wall whose lower edge is ``gap`` above the footprint's top side."""
    top = 5 + SEDAN.half_width
    wall = [[0, top + gap], [40, top + gap], [40, 20], [0, 20]]
    return Scene.build(name="t", workspace=[[-10, -10], [50, -10], [50, 30], [-10, 30]], obstacles=[wall],
                       start=[0, 0, 0], goal=[30, 0, 0], vehicle=SEDAN)


def plan_with(anchor):
    return ManeuverPlan((PlanSegment(anchor, "forward", "stage"), PlanSegment(Pose(30, 0, 0), "reverse", "park")))


def test_defaults_are_the_papers_weights():
    assert (P.w_pos_min, P.w_pos_max, P.w_theta_int, P.w_pos_goal, P.w_theta_goal) == (80, 200, 400, 1000, 2000)
    assert P.soft_constraints is True


@pytest.mark.parametrize(
    "gap, rho, radius, w_pos",
    [
        (0.30, 0.30, 0.15, 200 * 0.10 / 0.15),  # r = k rho
        (0.10, 0.10, 0.10, 200.0),  # k rho = 0.05 < r_min
        (3.00, 1.00, 0.50, 80.0),  # rho capped at 1 m, r = eps_task, w_pos = w_pos_min
    ],
)
def test_intermediate_segment_hand_computed(gap, rho, radius, w_pos):
    scene = wall_scene(gap)
    g0, g1 = ground_plan(plan_with(Pose(10, 5, 0)), scene)
    assert g0.rho == pytest.approx(rho, abs=1e-9)
    assert g0.radius == pytest.approx(radius, abs=1e-9)
    assert g0.w_pos == pytest.approx(w_pos, rel=1e-9)
    assert g0.w_theta == 400.0 and g0.heading_tol == P.heading_tol
    assert (g0.index, g0.mode, g0.rationale, g0.is_final) == (0, "forward", "stage", False)
    assert g0.anchor == Pose(10, 5, 0)
    assert g1.index == 1


def test_colliding_anchor_gets_r_min():
    scene = wall_scene(0.3)
    g0, _ = ground_plan(plan_with(Pose(10, 5.5, 0)), scene)  # footprint overlaps the wall
    assert g0.rho == 0.0 and g0.radius == P.r_min and g0.w_pos == P.w_pos_max


def test_final_segment_is_the_goal_region():
    scene = wall_scene(0.3)
    plan = ManeuverPlan((PlanSegment(Pose(30.01, 0.0, 0.0), "reverse", "park"),))
    (g,) = ground_plan(plan, scene)
    assert g.is_final and g.anchor == scene.goal and g.rho is None
    assert (g.radius, g.heading_tol, g.w_pos, g.w_theta) == (GOAL_RADIUS, GOAL_HEADING_TOL, 1000.0, 2000.0)
    # inside the validator's task tolerance, with room for tracking and numerical slack
    tol = ValidationOptions()
    assert 0.0 < g.radius <= 0.5 * tol.goal_position_tol and 0.0 < g.heading_tol <= 0.5 * tol.goal_heading_tol
    (exact,) = ground_plan(plan, scene, GroundingParams(goal_radius=0.0, goal_heading_tol=0.0))
    assert (exact.radius, exact.heading_tol) == (0.0, 0.0)  # the paper's T_N = {p_g}


def test_ablation_treats_every_endpoint_as_task_goal():
    scene = wall_scene(0.3)
    g0, g1 = ground_plan(plan_with(Pose(10, 5, 0)), scene, GroundingParams(soft_constraints=False))
    assert (g0.radius, g0.heading_tol, g0.w_pos, g0.w_theta) == (GOAL_RADIUS, GOAL_HEADING_TOL, 1000.0, 2000.0)
    assert g0.anchor == Pose(10, 5, 0) and not g0.is_final
    assert g0.rho == pytest.approx(0.3)  # still reported for diagnosis
    assert g1.is_final


def test_custom_params_change_the_mapping():
    scene = wall_scene(0.3)
    g0, _ = ground_plan(plan_with(Pose(10, 5, 0)), scene, GroundingParams(k=1.0, rho_cap=0.2, heading_tol=0.3))
    assert g0.rho == pytest.approx(0.2) and g0.radius == pytest.approx(0.2) and g0.heading_tol == 0.3


def test_params_reject_unknown_keys_and_bad_values():
    with pytest.raises(TypeError):
        GroundingParams(r_mn=0.1)
    with pytest.raises(TypeError, match=r"unknown GroundingParams key\(s\) \['kk'\]"):
        GroundingParams.from_mapping({"k": 0.4, "kk": 1})
    assert GroundingParams.from_mapping({"k": 0.4}).k == 0.4
    with pytest.raises(TypeError):
        P.with_(nope=1)
    assert P.with_(k=0.7).k == 0.7 and P.k == 0.5
    for bad in ({"r_min": 0.0}, {"eps_task": 0.05}, {"k": float("nan")}, {"w_pos_min": 300.0},
                {"heading_tol": -0.1}, {"rho_cap": "1"}, {"goal_radius": -0.01}, {"goal_heading_tol": 4.0}):
        with pytest.raises(ValueError):
            GroundingParams(**bad)
    with pytest.raises(TypeError):
        GroundingParams(soft_constraints=1)
    with pytest.raises(AttributeError):
        P.k = 3.0  # frozen


@given(st.floats(0.0, 5.0))
def test_radius_and_weight_bounds(rho):
    r = tolerance_radius(rho, P)
    assert P.r_min <= r <= P.eps_task
    w = position_weight(r, P)
    assert P.w_pos_min <= w <= P.w_pos_max
    assert position_weight(r + 0.01, P) <= w  # a wider tolerance never pulls harder


def _seg(anchor, radius, heading_tol):
    return GroundedSegment(0, anchor, "forward", "", 1.0, radius, heading_tol, 100.0, 400.0, False)


def test_in_terminal_region():
    seg = _seg(Pose(1.0, 2.0, math.pi - 0.05), 0.2, 0.15)
    assert in_terminal_region(Pose(1.0, 2.0, math.pi - 0.05), seg)
    assert in_terminal_region(Pose(1.2, 2.0, -math.pi + 0.05), seg)  # wrapped heading difference 0.1
    assert not in_terminal_region(Pose(1.21, 2.0, math.pi - 0.05), seg)
    assert not in_terminal_region(Pose(1.0, 2.0, math.pi - 0.25), seg)
    assert in_terminal_region(Pose(1.21, 2.0, math.pi - 0.05), seg, pos_slack=0.02)
    point = _seg(Pose(0.0, 0.0, 0.0), 0.0, 0.0)
    assert in_terminal_region(Pose(0.0, 0.0, 0.0), point)
    assert not in_terminal_region(Pose(1e-6, 0.0, 0.0), point)


def test_terminal_region_dict_is_json_and_world_frame():
    seg = _seg(Pose(1.0, 2.0, 0.5), 0.2, 0.15)
    d = terminal_region_dict(seg, origin=(100.0, 200.0))
    assert d["anchor"] == [101.0, 202.0, 0.5]
    assert d["radius"] == 0.2 and d["heading_tol"] == 0.15 and d["is_final"] is False
    json.dumps(d)


def test_goal_region_lets_the_last_in_slot_correction_of_a_parallel_park_solve():
    """The reason for the goal region (docs/grounding.md): from the cusp where the certificate of
    parallel-05 starts its last forward move (it ends 0.010 m and 0.12 deg from the goal), the
    segment OCP reaches the goal region but not the exact goal."""
    scene = builtin_scene("parallel-05")
    tr = certificate_trajectory(load_certificate("parallel-05"), scene)
    forward = np.flatnonzero(tr.v > 0.0)
    last = tr.segment[forward[-1]]  # the last forward gear
    cusp = int(np.flatnonzero((tr.segment == last) & (tr.v > 0.0))[0]) - 1  # at rest before it
    x0 = np.array([tr.x[cusp], tr.y[cusp], tr.theta[cusp], 0.0, tr.delta[cusp]])
    assert tr.v[cusp] == 0.0 and 6.5 < math.degrees(tr.theta[cusp]) < 7.5
    plan = ManeuverPlan((PlanSegment(scene.goal, "forward", "last correction"),))
    (region,) = ground_plan(plan, scene)
    (point,) = ground_plan(plan, scene, GroundingParams(goal_radius=0.0, goal_heading_tol=0.0))
    res = solve_segment(scene, x0, region)
    assert res.success, res.diagnostics.summary
    end = Pose(*res.final_state[:3])
    assert end.distance_to(scene.goal) <= GOAL_RADIUS + 1e-3 and end.heading_error(scene.goal) <= GOAL_HEADING_TOL + 1e-3
    assert not solve_segment(scene, x0, point).success
