"""The joint re-solve of two consecutive segments (one NLP, the cusp free in T_i)."""

from __future__ import annotations

import math

import numpy as np

from parkmind.ocp.grounding import ground_plan
from parkmind.ocp.joint import solve_pair
from parkmind.ocp.segment import solve_segment
from parkmind.ocp.sequential import initial_state
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene import Pose
from parkmind.scene.builtin import builtin_scene

# parallel-05, the geometric decider's first proposal: the second forward move (out of the
# street's far end, back towards the slot) cannot keep d_safe from where the first one ended
SCENE = builtin_scene("parallel-05")
PLAN = ManeuverPlan((
    PlanSegment(Pose(0.05977322561498433, 3.2045603629148554, -0.4487989505128276), "forward"),
    PlanSegment(Pose(6.460313281066983, 3.0789881524633254, 0.14959965017094268), "forward"),
    PlanSegment(Pose(1.2049090409904761, 1.089460368509867, 0.11930098684518198), "reverse"),
    PlanSegment(SCENE.goal, "forward"),
))


def _in_region(state, seg) -> bool:
    dpos = math.hypot(state[0] - seg.anchor.x, state[1] - seg.anchor.y)
    dth = abs(math.remainder(state[2] - seg.anchor.theta, 2 * math.pi))
    return dpos <= seg.radius + 1e-3 and dth <= seg.heading_tol + 1e-3


def test_two_segments_solved_jointly_where_the_sequence_fails():
    g = ground_plan(PLAN, SCENE)
    x0 = initial_state(SCENE)
    first = solve_segment(SCENE, x0, g[0])
    assert first.success
    assert not solve_segment(SCENE, first.final_state, g[1]).success  # the greedy end of segment 0 blocks it
    pair, record = solve_pair(SCENE, x0, g[0], g[1], first)
    assert pair is not None, record
    a, b = pair
    assert a.success and b.success and (a.segment, b.segment) == (0, 1)
    np.testing.assert_allclose([a.trajectory.x[0], a.trajectory.y[0], a.trajectory.theta[0]], x0[:3], atol=1e-9)
    # b starts exactly where a ends, at rest, inside T_0; it ends at rest inside T_1
    end_a = a.final_state
    start_b = np.array([b.trajectory.x[0], b.trajectory.y[0], b.trajectory.theta[0], b.trajectory.v[0], b.trajectory.delta[0]])
    np.testing.assert_allclose(start_b, end_a, atol=1e-9)
    assert abs(end_a[3]) < 1e-6 and abs(b.final_state[3]) < 1e-6
    assert _in_region(end_a, g[0]) and _in_region(b.final_state, g[1])
    # each part keeps its segment's gear (forward here) and is clear of the scene; the margins
    # (d_safe at the knots and hulls) are what evaluate_iterate checked for the "solved" status
    assert np.all(a.trajectory.v >= -1e-6) and np.all(b.trajectory.v >= -1e-6)
    assert min(a.diagnostics.min_clearance, b.diagnostics.min_clearance) > 0.0
    assert record.reason.startswith("joint re-solve of segments 0-1")


# dead-end-05, the geometric decider's first proposal: after the fourth gear change the last
# reverse ends where the forward move out beside the parked car cannot start
DEAD_END = builtin_scene("dead-end-05")
DEAD_END_PLAN = ManeuverPlan((
    PlanSegment(Pose(-4.6819000270936595, 2.7480988603384278, -0.4634064232078199), "forward"),
    PlanSegment(Pose(-7.072763574916343, 5.323015984346924, -1.181484744028344), "reverse"),
    PlanSegment(Pose(-6.754725276854971, 4.172212036524857, -1.4208441843018522), "forward"),
    PlanSegment(Pose(-6.989042609808989, 6.060766113054277, -1.5857562918119914), "reverse"),
    PlanSegment(Pose(-7.516596080528673, 3.8989974065524327, -2.034555242324819), "forward"),
    PlanSegment(Pose(-6.553698556616946, 5.2243121497309915, -2.3636744727008923), "reverse"),
    PlanSegment(DEAD_END.goal, "forward"),
))
END_OF_SEGMENT_4 = [-7.50142683932376, 3.8906305768087552, -2.025933795352883, 0.0, -0.49513308517548843]


def test_a_cusp_solved_jointly_keeps_each_gear_and_stops_in_its_region():
    g = ground_plan(DEAD_END_PLAN, DEAD_END)
    x0 = np.array(END_OF_SEGMENT_4)
    first = solve_segment(DEAD_END, x0, g[5])
    assert first.success
    assert not solve_segment(DEAD_END, first.final_state, g[6]).success
    pair, record = solve_pair(DEAD_END, x0, g[5], g[6], first)
    assert pair is not None, record
    a, b = pair
    assert (a.segment, b.segment) == (5, 6) and a.success and b.success
    assert np.all(a.trajectory.v <= 1e-6) and np.all(b.trajectory.v >= -1e-6)  # reverse, then forward
    assert abs(a.final_state[3]) < 1e-6 and _in_region(a.final_state, g[5])
    assert b.trajectory.x[0] == a.trajectory.x[-1] and _in_region(b.final_state, g[6]) and g[6].is_final
