"""The geometric decider: proposals per family, determinism, revision from feedback, knowledge,
the feedback text, and end-to-end solves."""

from __future__ import annotations

import math

import numpy as np
import pytest

from parkmind.decision.base import Decider, DecisionContext, FailureEvidence, Feedback
from parkmind.decision.evidence import describe_evidence
from parkmind.decision.geometric import GeometricDecider
from parkmind.decision.geometric.reach import point_rect_distance
from parkmind.decision.geometric.revise import hit_point
from parkmind.geometry import in_cfree, signed_clearance
from parkmind.io import load_scene
from parkmind.knowledge.base import KnowledgeEntry
from parkmind.ocp.sequential import solve_plan
from parkmind.plan.schema import parse_plan, plan_to_dict
from parkmind.scene.builtin import builtin_scene

ONE_PER_FAMILY = ["bay-reverse-01", "parallel-01", "angled-01", "garage-01", "dead-end-01", "aisle-exit-01",
                  "l-corridor-01", "clutter-01"]


@pytest.fixture(scope="module")
def decider():
    return GeometricDecider()


def _ctx(**kw) -> DecisionContext:
    return DecisionContext(attempt=kw.pop("attempt", 0), max_attempts=3, **kw)


@pytest.mark.parametrize("name", ONE_PER_FAMILY)
def test_proposal_ends_at_the_goal_with_collision_free_anchors_and_rationales(decider, name):
    scene = builtin_scene(name)
    prop = decider.propose(scene, _ctx())
    assert prop.plan is not None, prop.error
    segs = prop.plan.segments
    assert 1 <= len(segs) <= decider.options.max_segments
    assert segs[-1].anchor == scene.goal
    for seg in segs[:-1]:
        assert in_cfree(scene, seg.anchor.as_array()), seg
    assert all(seg.mode in ("forward", "reverse") and len(seg.rationale) > 40 for seg in segs)
    assert "goal" in segs[-1].rationale
    # a valid plan file in the world frame
    again = parse_plan(plan_to_dict(prop.plan, scene), scene)
    assert len(again.segments) == len(segs)
    assert isinstance(decider, Decider)


def test_the_confined_goal_is_entered_in_one_sweep_from_open_space(decider):
    scene = builtin_scene("bay-reverse-01")
    segs = decider.propose(scene, _ctx()).plan.segments
    assert segs[-1].mode == "reverse"  # nose to the aisle: back in
    staging = segs[-2].anchor
    assert staging.y > 0.0  # the staging pose is in the aisle, not in the bay row
    assert signed_clearance(scene, staging.as_array()).value > 0.15


def test_proposals_are_deterministic():
    scene = builtin_scene("angled-03")
    plans = [GeometricDecider().propose(scene, _ctx()).plan for _ in range(2)]
    same_decider = GeometricDecider()
    plans += [same_decider.propose(scene, _ctx()).plan for _ in range(2)]
    first = plans[0]
    for p in plans[1:]:
        assert p == first  # frozen dataclasses: anchors, modes and rationales all equal


def _collision_evidence(decider, scene, plan, amount=0.12):
    """Synthetic evidence: the final segment's footprint collides where its guess passes closest
    to an obstacle, by ``amount`` [m] (the OCP's solution cut that corner)."""
    m = decider.model(scene)
    segs = plan.segments
    a = scene.start.as_array() if len(segs) == 1 else segs[-2].anchor.as_array()
    path = m.connector.path(a, scene.goal.as_array(), segs[-1].direction, 1.0)
    path = path[1:-1] if len(path) > 2 else path
    dists = np.array([[scene.obstacles[j].distance(_fp(scene, p)) for j in range(len(scene.obstacles))] for p in path])
    k, j = np.unravel_index(int(np.argmin(dists)), dists.shape)
    pose = path[k]
    worst = {"kind": "obstacle", "amount": amount, "unit": "m", "step": 20, "time": 8.0,
             "pose": [pose[0] + scene.origin[0], pose[1] + scene.origin[1], pose[2]], "obstacle": int(j), "edge": None,
             "clearance": 0.05 - amount, "detail": ""}
    i = len(segs) - 1
    ev = FailureEvidence(attempt=0, stage="solve", message=f"segment {i} failed (collision)",
                         plan=plan_to_dict(plan, scene), failed_segment=i, segment_status="collision", worst=worst,
                         segment_summary=f"segment {i}: collision", terminal_reached=True,
                         terminal_position_error=0.0, terminal_heading_error=0.0,
                         rationales={i: segs[i].rationale})
    return ev, pose, int(j)


def _closest_approach(decider, scene, plan, point) -> float:
    """Smallest distance [m] from ``point`` to the footprints along the plan's guesses."""
    m = decider.model(scene)
    prev, best = scene.start.as_array(), np.inf
    for seg in plan.segments:
        b = seg.anchor.as_array()
        path = m.connector.path(prev, b, seg.direction, 1.0)
        best = min(best, float(np.min(point_rect_distance(scene.vehicle, path, point))))
        prev = b
    return best


def _fp(scene, pose):
    from parkmind.geometry import footprint

    return footprint(scene.vehicle, pose)


def test_revision_after_a_collision_changes_the_plan_and_gives_the_obstacle_room(decider):
    scene = builtin_scene("angled-03")
    first = decider.propose(scene, _ctx()).plan
    ev, pose, j = _collision_evidence(decider, scene, first)
    fb = decider.feedback(scene, ev, _ctx())
    second = decider.propose(scene, _ctx(attempt=1, history=((plan_to_dict(first, scene), fb),)))
    assert second.plan is not None, second.error
    assert second.plan != first
    changed = [(a.anchor, a.mode) != (b.anchor, b.mode) for a, b in zip(first.segments, second.plan.segments)]
    assert len(first.segments) != len(second.plan.segments) or any(changed)
    assert any("collided with obstacle" in n for n in second.notes)
    # the hot spot where the footprint hit obstacle j: the new plan keeps further away from it.
    # The required distance is a priced (soft) constraint of the search, so how much further
    # depends on the alternatives the candidates offer (0.02-0.34 m across candidate settings)
    point = hit_point(scene, pose, j, None)
    assert _closest_approach(decider, scene, second.plan, point) > _closest_approach(decider, scene, first, point) + 0.01


def test_without_feedback_a_later_attempt_is_the_next_candidate(decider):
    scene = builtin_scene("bay-reverse-01")
    first = decider.propose(scene, _ctx()).plan
    ctx = _ctx(attempt=1, history=((plan_to_dict(first, scene), None),), feedback_enabled=False)
    second = decider.propose(scene, ctx)
    assert second.plan is not None and second.plan != first
    third = decider.propose(scene, _ctx(attempt=2, feedback_enabled=False,
                                        history=((plan_to_dict(first, scene), None),
                                                 (plan_to_dict(second.plan, scene), None))))
    assert third.plan is not None and third.plan not in (first, second.plan)


def test_a_failed_final_entry_prefers_switching_the_entry_mode_when_possible(decider):
    scene = builtin_scene("clutter-01")
    first = decider.propose(scene, _ctx()).plan
    ev, _, _ = _collision_evidence(decider, scene, first)
    second = decider.propose(scene, _ctx(attempt=1, history=((plan_to_dict(first, scene), Feedback("", ev)),)))
    assert second.plan is not None
    assert any("final entry" in n for n in second.notes)


@pytest.mark.parametrize("tag,mode", [("final_mode:forward", "reverse"), ("final_mode:reverse", "forward")])
def test_forbidden_final_mode_is_honoured(decider, tag, mode):
    scene = builtin_scene("clutter-01")
    k = KnowledgeEntry(id="k7", scene_description="clutter lots", forbidden=(f"do not end this way ({tag})",))
    prop = decider.propose(scene, _ctx(knowledge=(k,)))
    assert prop.plan is not None
    assert prop.plan.segments[-1].mode == mode
    assert any("k7: forbidden " + tag in n for n in prop.notes)


def test_max_segments_and_first_mode_tags_are_honoured(decider):
    scene = builtin_scene("bay-reverse-01")
    k = KnowledgeEntry(id="k2", scene_description="", allowed=("max_segments:2", "first_mode:forward"))
    prop = decider.propose(scene, _ctx(knowledge=(k,)))
    assert prop.plan is not None and len(prop.plan.segments) <= 2 and prop.plan.segments[0].mode == "forward"


def test_feedback_text_is_a_maneuver_level_diagnosis(decider):
    scene = builtin_scene("bay-reverse-01")
    first = decider.propose(scene, _ctx()).plan
    ev, _, j = _collision_evidence(decider, scene, first)
    fb = decider.feedback(scene, ev, _ctx())
    assert fb.evidence is ev
    assert fb.text.startswith(describe_evidence(ev))
    assert "Maneuver-level diagnosis" in fb.text
    assert f"obstacle {j}" in fb.text and "final entry" in fb.text
    assert any(part in fb.text for part in ("corner", "overhang", "side"))
    assert "Revision for the next attempt" in fb.text


def test_a_proposal_without_a_plan_is_an_error_not_an_exception():
    scene = builtin_scene("bay-reverse-01")
    k = KnowledgeEntry(id="k3", scene_description="", allowed=("max_segments:1",), forbidden=("final_mode:reverse",))
    prop = GeometricDecider(max_evaluations=200, max_restarts=2).propose(scene, _ctx(knowledge=(k,)))
    # one forward segment from the aisle straight into a bay that faces the aisle cannot exist
    assert prop.plan is None or prop.plan.segments[0].mode == "forward"
    if prop.plan is None:
        assert "no plan" in prop.error


@pytest.mark.parametrize("name", ["bay-reverse-01", "/work/shared/data/tpcap/Case4.csv"])
def test_end_to_end_the_proposal_solves_and_validates(decider, name):
    try:
        scene = load_scene(name)
    except Exception as exc:  # the shared TPCAP data may be absent on another machine
        pytest.skip(f"scene not available: {exc}")
    prop = decider.propose(scene, _ctx())
    res = solve_plan(scene, prop.plan)
    assert res.success, res.message
    assert math.isclose(res.trajectory.x[-1], scene.goal.x, abs_tol=0.05)


def _miss_evidence(scene, plan, offset):
    """Synthetic evidence: the final segment missed its terminal region, starting ``offset``
    (position [m], heading [rad]) from the previous anchor."""
    i = len(plan.segments) - 1
    worst = {"kind": "terminal_position", "amount": 0.09, "unit": "m", "step": 15, "time": 4.0, "pose": None,
             "obstacle": None, "edge": None, "clearance": None, "detail": "end position is 0.114 m from the anchor"}
    prev = plan.segments[i - 1].anchor
    return FailureEvidence(attempt=0, stage="solve", message=f"segment {i} failed (terminal_region_missed)",
                           plan=plan_to_dict(plan, scene), failed_segment=i, segment_status="terminal_region_missed",
                           worst=worst, segment_summary=f"segment {i}: terminal_region_missed", terminal_reached=False,
                           terminal_position_error=0.114, terminal_heading_error=0.01,
                           rationales={i: plan.segments[i].rationale},
                           start_pose=(prev.x + scene.origin[0], prev.y + scene.origin[1], prev.theta), start_offset=offset)


@pytest.mark.parametrize("offset, blamed", [((0.06, 0.06), "previous"), ((0.001, 0.001), "failed")])
def test_a_miss_after_a_drifted_start_revises_the_approach_not_the_failed_segment(decider, offset, blamed):
    scene = builtin_scene("bay-reverse-01")
    first = decider.propose(scene, _ctx()).plan
    assert len(first.segments) >= 2
    ev = _miss_evidence(scene, first, offset)
    fb = decider.feedback(scene, ev, _ctx())
    second = decider.propose(scene, _ctx(attempt=1, history=((plan_to_dict(first, scene), fb),)))
    assert second.plan is not None and second.plan != first
    drifted = [n for n in second.notes if "made no progress from where segment" in n]
    staged = [n for n in second.notes if "missed its terminal region: a staging pose is added" in n]
    if blamed == "previous":
        assert drifted and not staged
        # the approach to the previous anchor (start -> anchor 0 for a two-segment plan) is not reused
        n = len(first.segments)
        prev = scene.start if n == 2 else first.segments[n - 3].anchor
        uses = any(s.mode == first.segments[n - 2].mode and s.anchor == first.segments[n - 2].anchor
                   and (k == 0 and prev == scene.start or k > 0 and second.plan.segments[k - 1].anchor == prev)
                   for k, s in enumerate(second.plan.segments))
        assert not uses
    else:
        assert staged and not drifted


def _gears(plan) -> str:
    return "".join("F" if s.mode == "forward" else "R" for s in plan.segments)


def test_mode_sequence_tags_are_tried_first_or_never(decider):
    scene = builtin_scene("bay-reverse-01")
    free = decider.propose(scene, _ctx()).plan
    assert _gears(free) == "FR"
    first = decider.propose(scene, _ctx(knowledge=(KnowledgeEntry("k", allowed=("modes:frf",)),)))
    assert _gears(first.plan) == "FRF" and any("for the sequence FRF: found" in n for n in first.notes)
    never = decider.propose(scene, _ctx(knowledge=(KnowledgeEntry("k", forbidden=("modes:fr",)),)))
    assert never.plan is not None and _gears(never.plan) != "FR"


def test_staging_box_tags_place_or_exclude_the_last_staging_pose(decider):
    scene = builtin_scene("bay-reverse-01")
    goal = scene.goal
    stage = decider.propose(scene, _ctx()).plan.segments[-2].anchor
    # the default staging pose in the goal's frame (x along the goal heading, y to its left)
    dx, dy = stage.x - goal.x, stage.y - goal.y
    xg = dx * math.cos(goal.theta) + dy * math.sin(goal.theta)
    yg = -dx * math.sin(goal.theta) + dy * math.cos(goal.theta)
    box = f"{xg - 0.5:.2f},{xg + 0.5:.2f},{yg - 0.5:.2f},{yg + 0.5:.2f}"
    kept = decider.propose(scene, _ctx(knowledge=(KnowledgeEntry("k", allowed=(f"stage_box:{box}",)),))).plan
    assert kept.segments[-2].anchor == stage
    moved = decider.propose(scene, _ctx(knowledge=(KnowledgeEntry("k", forbidden=(f"stage_box:{box}",)),))).plan
    last = moved.segments[-2].anchor
    dx, dy = last.x - goal.x, last.y - goal.y
    xg2 = dx * math.cos(goal.theta) + dy * math.sin(goal.theta)
    yg2 = -dx * math.sin(goal.theta) + dy * math.cos(goal.theta)
    assert not (abs(xg2 - xg) <= 0.5 and abs(yg2 - yg) <= 0.5)


def test_segment_cap_and_search_effort_tags_rebuild_the_scene_model():
    decider = GeometricDecider()
    scene = builtin_scene("bay-reverse-01")
    k = KnowledgeEntry("k", allowed=("plan up to 12 segments (segment_cap:12, turn_search:2)",))
    prop = decider.propose(scene, _ctx(knowledge=(k,)))
    assert prop.plan is not None and any("max_segments=12" in n for n in prop.notes)
    overridden = decider.model(scene, {"max_segments": 12, "maneuver_budget": 600, "maneuver_extend": 1600,
                                       "maneuver_goal_extend": 6000, "maneuver_escalate_always": True})
    assert overridden.options.max_segments == 12 and overridden is not decider.model(scene)
    assert decider.model(scene).options == decider.options
