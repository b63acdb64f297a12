"""The multi-point-turn search of the geometric decider (parkmind.decision.geometric.maneuver)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from parkmind.decision.base import DecisionContext
from parkmind.decision.geometric import GeometricDecider, GeometricOptions
from parkmind.decision.geometric.candidates import CandidateBuilder
from parkmind.decision.geometric.heuristic import GoalDistance
from parkmind.decision.geometric.maneuver import (
    JOIN_MARGIN,
    MIN_MOVE,
    TARGET_HEADING,
    ManeuverSearch,
    _thin,
    multi_point_turns,
)
from parkmind.decision.geometric.reach import Connector, FreeSpace
from parkmind.geometry import clearances
from parkmind.scene.builtin import builtin_scene
from parkmind.scene.pose import wrap_angle

OPTIONS = GeometricOptions()


@pytest.fixture(scope="module")
def dead_end():
    scene = builtin_scene("dead-end-01")
    free = FreeSpace(scene, OPTIONS.sdf_resolution)
    builder = CandidateBuilder(scene, free, OPTIONS)
    connector = Connector(free, OPTIONS.radius_factors, OPTIONS.sample_spacing, OPTIONS.hermite)  # as the decider's
    search = ManeuverSearch(builder, connector, OPTIONS)
    return scene, free, search


def _on_a_move(search, pose, parent, gear, relief) -> bool:
    """Whether ``pose`` is one of the stops of a move out of ``parent`` in ``gear``."""
    stops = np.array([p for p, _, _ in search.moves(parent, gear, relief)])
    return bool(np.any((np.hypot(*(stops[:, :2] - pose[:2]).T) < 1e-9) & (np.abs(stops[:, 2] - pose[2]) < 1e-9)))


def test_the_stops_of_a_move_are_driven_clear_of_the_scene(dead_end):
    scene, _, search = dead_end
    start = scene.start.as_array()
    for gear in (1, -1):
        for pose, length, note in search.moves(start, gear, 1.0):
            assert length >= MIN_MOVE
            assert clearances(scene, pose[None])[0] >= OPTIONS.swing_margin - 0.02  # SDF/exact tolerance
            assert note.startswith("forward" if gear > 0 else "reverse")
    # from the start of the dead end, full lock either way is blocked within a few metres; the
    # straight ahead reaches the end wall: every forward move stops before it
    forward = search.moves(start, 1, 1.0)
    assert forward and max(p[0] for p, _, _ in forward) < 0.0  # the end wall is at x = 0
    # a stop on a constant-curvature move lies on the circle of that curvature
    turned = [p for p, _, n in forward if "left at 100% lock" in n and "straight" not in n]
    assert turned
    r = scene.vehicle.min_turning_radius
    center = start[:2] + r * np.array([-math.sin(start[2]), math.cos(start[2])])
    for p in turned:
        assert math.hypot(p[0] - center[0], p[1] - center[1]) == pytest.approx(r, abs=1e-6)


def test_the_tree_is_a_chain_of_moves_and_joins_the_goal_tree(dead_end):
    scene, free, search = dead_end
    goal, start = scene.goal.as_array(), scene.start.as_array()
    to_goal, to_start = GoalDistance(free, goal[:2]), GoalDistance(free, start[:2])
    back = search.grow(goal, start, to_start, start[None], 300, 6)
    targets = np.vstack([goal[None], np.array(back.poses[1:])])
    fwd = search.grow(start, goal, to_goal, targets, 300, 6)
    # every node is a stop of a move out of its parent, in the gear recorded for it
    for tree in (fwd, back):
        for node in range(1, len(tree.poses), max(1, len(tree.poses) // 40)):
            parent = tree.parent[node]
            relief = 1.0 if parent == 0 else 0.0  # near the root only C_free is required
            assert _on_a_move(search, tree.poses[node], tree.poses[parent], tree.gear[node], relief)
            assert tree.depth[node] == tree.depth[parent] + 1 <= OPTIONS.max_segments - 2
    # the turn-around in the dead end is found: the forward tree meets the goal tree, and the
    # meeting connection is a single-gear guess that keeps the join margin
    assert fwd.joined
    conn = search.c
    for node, k in fwd.joined:
        a, b = fwd.poses[node], targets[k]
        assert any(conn.reach(a, b, d, JOIN_MARGIN).feasible for d in (1, -1))
        assert len(fwd.chain(node)) >= 2  # not a one-move shortcut: dead-end-01 needs a multi-point turn
    assert fwd.expansions <= 300


def test_multi_point_turn_candidates_are_deterministic_and_chained(dead_end):
    scene, free, search = dead_end
    goal, start = scene.goal.as_array(), scene.start.as_array()
    args = (search, scene, GoalDistance(free, goal[:2]), GoalDistance(free, start[:2]), start[None], goal[None])
    a, b = multi_point_turns(*args), multi_point_turns(*args)
    assert a and [c.pose for c in a] == [c.pose for c in b]
    assert {c.source for c in a} <= {"maneuver", "maneuver-goal"}
    assert all(c.clearance >= OPTIONS.swing_margin for c in a)
    assert all(abs(wrap_angle(c.pose[2])) <= math.pi for c in a)


def test_the_decider_plans_the_dead_end_turn_through_them():
    scene = builtin_scene("dead-end-01")
    ctx = DecisionContext(attempt=1, max_attempts=3)
    decider = GeometricDecider()
    p = decider.propose(scene, ctx)
    assert p.plan is not None and len(p.plan.segments) >= 4
    assert decider.model(scene).counts["maneuver"] > 0
    used = [s for s in p.plan.segments[:-1] if "multi-point turn" in s.rationale]
    assert used  # the staging poses of the turn come from the search
    cost = float(re.search(r"cost ([0-9.]+) m", next(n for n in p.notes if n.startswith("chosen"))).group(1))
    # without them the cheapest plan through the other candidates needs guesses that overlap
    # the scene (priced 40 m per metre of overlap), with them it does not
    assert cost < 200.0
    assert GeometricDecider(maneuver_budget=0).model(scene).counts["maneuver"] == 0


def test_the_budget_is_extended_only_while_nothing_joins(dead_end):
    scene, free, search = dead_end
    start, goal = scene.start.as_array(), scene.goal.as_array()
    field = GoalDistance(free, goal[:2])
    nowhere = np.array([[1.0e3, 1.0e3, 0.0]])  # beyond every join radius
    t = search.grow(start, goal, field, nowhere, 20, 6, extended=45)
    assert not t.joined and t.expansions == 45
    t = search.grow(start, goal, field, nowhere, 20, 6)
    assert t.expansions == 20
    # a target next to the start joins at once: the search ends within the plain budget
    ahead = start + np.array([2.0, 0.0, 0.0])
    t = search.grow(start, goal, field, ahead[None], 20, 1, extended=45)
    assert t.strong == 1 and t.expansions <= 20


def test_the_search_out_of_the_goal_can_be_extended_and_resumed(dead_end):
    scene, free, search = dead_end
    calls = []

    class Recording:
        o = GeometricOptions(maneuver_extend=80)
        last_goal_tree = None

        def grow(self, root, end, field, targets, budget, chains, extended=0, resume=None, join_expanded=True):
            calls.append((tuple(np.round(root, 6)), budget, extended, resume, join_expanded))
            return search.grow(root, end, field, targets, 5, chains, 5)  # keep it cheap

        def candidates(self, tree, source, extra=()):
            return search.candidates(tree, source, extra)

    goal, start = scene.goal.as_array(), scene.start.as_array()
    rec = Recording()
    args = (rec, scene, GoalDistance(free, goal[:2]), GoalDistance(free, start[:2]), start[None], goal[None])
    multi_point_turns(*args)
    (root_a, budget_a, ext_a, res_a, every_a), (root_b, budget_b, ext_b, _, _) = calls
    assert root_a == tuple(np.round(goal, 6)) and root_b == tuple(np.round(start, 6))  # out of the goal first
    assert ext_a == ext_b == 80 and budget_a == budget_b == OPTIONS.maneuver_budget
    assert res_a is None and every_a and rec.last_goal_tree is not None
    calls.clear()
    multi_point_turns(*args, goal_extend=1234, resume=rec.last_goal_tree)
    (_, _, ext_a, res_a, every_a), (_, _, ext_b, _, _) = calls
    assert ext_a == 1234 and ext_b == 80 and res_a is not None and not every_a


def test_a_resumed_search_grows_the_same_tree_as_one_run(dead_end):
    scene, free, search = dead_end
    start, goal = scene.start.as_array(), scene.goal.as_array()
    field = GoalDistance(free, goal[:2])
    nowhere = np.array([[1.0e3, 1.0e3, 0.0]])  # nothing joins: the extension decides
    once = search.grow(start, goal, field, nowhere, 10, 6, extended=40)
    part = search.grow(start, goal, field, nowhere, 10, 6, extended=15)
    assert part.expansions == 15
    resumed = search.grow(start, goal, field, nowhere, 10, 6, extended=40, resume=part)
    assert resumed is part and resumed.expansions == once.expansions == 40
    assert np.array_equal(np.array(resumed.poses), np.array(once.poses))
    assert resumed.parent == once.parent and resumed.gear == once.gear


def _cells(poses, cell):
    return [(int(np.floor(p[0] / cell)), int(np.floor(p[1] / cell)),
             int(np.floor(float(wrap_angle(p[2])) / (cell * TARGET_HEADING)))) for p in poses]


def test_thinning_keeps_the_first_stop_of_each_cell():
    poses = np.array([[0.10, 0.10, 0.00],   # cell A
                      [0.20, 0.30, 0.05],   # cell A again: dropped
                      [0.60, 0.10, 0.00],   # next cell in x
                      [0.10, 0.10, 1.00],   # cell A's position, another heading cell
                      [0.15, 0.12, 0.02]])  # cell A: dropped
    assert _thin(poses, 0.5).tolist() == [0, 2, 3]
    assert _thin(poses, 0.0).tolist() == [0, 1, 2, 3, 4]  # 0: every stop
    assert _thin(np.zeros((0, 3)), 0.5).tolist() == []


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(1, 40), st.just(3)),
              elements=st.floats(-6.0, 6.0, allow_nan=False)),
       st.sampled_from([0.25, 0.5, 1.0]))
def test_thinning_covers_every_cell_once(poses, cell):
    keep = _thin(poses, cell)
    assert np.all(np.diff(keep) > 0)  # sorted, no repeats: the goal tree's order is kept
    kept = _cells(poses[keep], cell)
    assert len(set(kept)) == len(kept) and set(kept) == set(_cells(poses, cell))
    first = {}
    for i, c in enumerate(_cells(poses, cell)):
        first.setdefault(c, i)
    assert sorted(first.values()) == keep.tolist()


def test_the_start_search_targets_the_thinned_goal_tree(dead_end):
    scene, free, search = dead_end
    seen = []

    class Recording:
        o = OPTIONS
        last_goal_tree = None

        def grow(self, root, end, field, targets, budget, chains, extended=0, resume=None, join_expanded=True):
            tree = search.grow(root, end, field, targets, 40, chains, 40)
            seen.append((targets, tree))
            return tree

        def candidates(self, tree, source, extra=()):
            return search.candidates(tree, source, extra)

    goal, start = scene.goal.as_array(), scene.start.as_array()
    multi_point_turns(Recording(), scene, GoalDistance(free, goal[:2]), GoalDistance(free, start[:2]),
                      start[None], goal[None])
    (_, back), (targets, _) = seen
    stops = np.array(back.poses[1:])
    assert len(stops) > 5
    expected = stops[_thin(stops, OPTIONS.maneuver_target_cell)]
    assert 1 < len(expected) < len(stops)  # the 0.5 m cells do merge stops of the 0.25 m tree
    assert np.array_equal(targets[0], goal) and np.array_equal(targets[1:], expected)
