"""solve_plan end to end: grounding, sequential OCPs with state hand-over, validation, JSON."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from parkmind.io import read_result_json, result_plan_and_trajectory, write_result_json
from parkmind.ocp.grounding import GroundingParams
from parkmind.ocp.result import SegmentDiagnostics, SegmentResult
from parkmind.ocp.sequential import PlanOptions, solve_plan
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene import Pose
from parkmind.scene.builtin import builtin_scene
from parkmind.trajectory import Trajectory
from parkmind.validation import validate

SCENE = builtin_scene("bay-reverse-01")
GOOD = ManeuverPlan((
    PlanSegment(Pose(6.0, 3.5, 0.5), "forward", "pull past the bay, nose toward the far wall"),
    PlanSegment(SCENE.goal, "reverse", "reverse into the bay"),
))


def test_two_segment_plan_validates_and_hands_over_the_full_state():
    res = solve_plan(SCENE, GOOD)
    assert res.success and res.status == "validated", res.message
    first, second = res.segments
    # x_init of segment 1 is segment 0's optimized end state, including v and delta
    end0 = first.final_state
    tr1 = second.trajectory
    start1 = np.array([tr1.x[0], tr1.y[0], tr1.theta[0], tr1.v[0], tr1.delta[0]])
    np.testing.assert_allclose(start1, end0, atol=1e-9)
    assert res.metrics.gear_shifts == 1
    assert res.metrics.terminal_position_error < 0.01
    assert set(res.timing) >= {"grounding", "segments", "validation", "total"}


def test_result_json_has_the_documented_keys_and_round_trips(tmp_path):
    res = solve_plan(SCENE, GOOD)
    path = write_result_json(res.to_dict(SCENE), tmp_path / "r.json")
    data = json.loads(path.read_text())
    assert {"success", "plan", "trajectory", "validation", "metrics", "timing", "segments"} <= set(data)
    assert data["backtracked"] == [] and data["joined"] == []
    assert set(data["trajectory"]) >= {"t", "x", "y", "theta", "v", "delta", "a", "steer_rate"}
    assert set(data["metrics"]) >= {"gear_shifts", "mean_abs_curvature", "max_abs_dcurvature_ds",
                                    "terminal_position_error", "terminal_heading_error_deg"}
    plan, traj = result_plan_and_trajectory(read_result_json(path), SCENE)
    assert len(plan) == 2
    assert validate(SCENE, traj, res.grounded).ok


def test_anchor_inside_an_obstacle_fails_with_a_diagnosis_naming_segment_and_obstacle():
    plan = ManeuverPlan((
        PlanSegment(Pose(-2.6, -2.5, np.pi / 2), "reverse", "back into the neighbouring bay"),
        PlanSegment(SCENE.goal, "forward", "then go to the goal"),
    ))
    res = solve_plan(SCENE, plan)
    assert not res.success and res.status == "segment_failed" and res.failed_segment == 0
    diag = res.segments[0].diagnostics
    assert any(v.kind == "obstacle" and v.obstacle == 1 for v in diag.violations)
    assert any("obstacles[1]" in a for a in diag.anchor_violations)
    assert "segment 0" in diag.summary and "obstacles[1]" in diag.summary
    assert len(res.segments) == 1  # the sequence stops at the failed segment
    assert res.to_dict(SCENE)["failed_segment"] == 0


def test_without_soft_constraints_intermediate_endpoints_are_hard():
    params = GroundingParams(soft_constraints=False)
    res = solve_plan(SCENE, GOOD, PlanOptions(grounding=params))
    g0 = res.grounded[0]
    assert (g0.radius, g0.heading_tol) == (params.goal_radius, params.goal_heading_tol)  # like the task goal
    if res.segments[0].success:
        tr = res.segments[0].trajectory
        assert math.hypot(tr.x[-1] - 6.0, tr.y[-1] - 3.5) < params.goal_radius + 2e-3


class _FakeSegments:
    """Stands in for ``solve_segment``: segment 1 only solves from an end of segment 0 within
    1 cm of its anchor; segment 0 ends ``offset`` m off its anchor unless its region is tight."""

    def __init__(self, offset: float):
        self.offset, self.calls = offset, []

    def __call__(self, scene, x_init, seg, options, *, transcription, solver):
        from parkmind.ocp import sequential

        self.calls.append((seg.index, seg.radius))
        end = np.array([seg.anchor.x, seg.anchor.y, seg.anchor.theta, 0.0, 0.0])
        if seg.index == 0 and seg.radius > sequential.TIGHT_RADIUS:
            end[0] += self.offset
        ok = seg.index == 0 or math.hypot(x_init[0] - self.anchor0.x, x_init[1] - self.anchor0.y) < 0.01
        traj = Trajectory(t=np.array([0.0, 1.0]), x=np.array([x_init[0], end[0]]), y=np.array([x_init[1], end[1]]),
                          theta=np.array([x_init[2], end[2]]), v=np.zeros(2), delta=np.zeros(2), a=np.zeros(2),
                          steer_rate=np.zeros(2), segment=np.full(2, seg.index))
        diag = SegmentDiagnostics(None, (), ok, 0.0, 0.0, seg.radius, seg.heading_tol, 1.0, 0, "", 0.0, (),
                                  summary=f"segment {seg.index}: {'solved' if ok else 'solver_failed'}")
        return SegmentResult(ok, "solved" if ok else "solver_failed", "fake", 1, 0.01, 0.0, traj, diag, seg.index)


class _FakeChain:
    """Stands in for ``ocp.joint.solve_chain``: records its calls, solves every segment iff ``ok``."""

    def __init__(self, segments: _FakeSegments, ok: bool):
        self.segments, self.ok, self.calls = segments, ok, []

    def __call__(self, scene, x_init, segs, solved, options, *, transcription, solver):
        self.calls.append(tuple(s.index for s in segs))
        ok = self.ok(len(segs)) if callable(self.ok) else self.ok
        record = SimpleNamespace(solve_time=0.02, reason="joint", status="solved" if ok else "collision")
        if not ok:
            return None, record
        out, x = [], x_init
        for seg in segs:
            r = self.segments(scene, x, seg, options, transcription=transcription, solver=solver)
            out.append(replace(r, success=True, status="solved"))
            x = r.final_state
        return tuple(out), record


def _two_segment(monkeypatch, offset, pair_ok=False):
    from parkmind.ocp import sequential

    scene = builtin_scene("bay-reverse-01")
    plan = ManeuverPlan((PlanSegment(Pose(0.0, 3.0, 0.0), "forward", "stage"), PlanSegment(scene.goal, "reverse", "in")))
    fake = _FakeSegments(offset)
    fake.anchor0 = plan.segments[0].anchor
    fake.pair = _FakeChain(fake, pair_ok)
    monkeypatch.setattr(sequential, "solve_segment", fake)
    monkeypatch.setattr(sequential, "solve_chain", fake.pair)
    monkeypatch.setattr(sequential, "validate", lambda *a, **k: SimpleNamespace(ok=True))
    monkeypatch.setattr(sequential, "compute_metrics", lambda *a, **k: None)
    return scene, plan, fake


def test_backtracking_tightens_the_previous_segment_when_the_next_fails(monkeypatch):
    scene, plan, fake = _two_segment(monkeypatch, offset=0.2)
    res = solve_plan(scene, plan)
    assert res.success and res.backtracked == (0,)
    assert [c[0] for c in fake.calls] == [0, 1, 0, 1]  # solve 0, fail 1, tighten 0, retry 1
    assert fake.pair.calls == [] and res.joined == ()  # the retry solved: no joint re-solve
    assert res.grounded[0].radius <= 0.005 + 1e-12 and res.grounded[0].heading_tol <= 0.005 + 1e-12
    assert res.grounded[1].is_final and not res.grounded[0].is_final


def test_no_backtracking_when_switched_off_or_already_on_the_anchor(monkeypatch):
    scene, plan, fake = _two_segment(monkeypatch, offset=0.2)
    res = solve_plan(scene, plan, PlanOptions(backtrack=False, joint_depth=0))
    assert not res.success and res.failed_segment == 1 and res.backtracked == () and fake.pair.calls == []
    scene, plan, fake = _two_segment(monkeypatch, offset=0.0)  # on the anchor: segment 1 solves at once
    res = solve_plan(scene, plan)
    assert res.success and res.backtracked == () and len(fake.calls) == 2


def test_joint_re_solve_is_the_fallback_after_backtracking(monkeypatch):
    scene, plan, fake = _two_segment(monkeypatch, offset=0.2)
    res = solve_plan(scene, plan, PlanOptions(backtrack=False))  # segment 1 fails from the greedy end of 0
    assert fake.pair.calls == [(0, 1)] and res.joined == (0,)
    assert not res.success and res.failed_segment == 1  # the joint solve did not pass its checks either
    assert res.segments[1].diagnostics.summary.endswith("; then joint: collision")  # recorded with the failure
    assert len(res.segments[1].diagnostics.tries) == 1
    scene, plan, fake = _two_segment(monkeypatch, offset=0.2, pair_ok=True)
    res = solve_plan(scene, plan, PlanOptions(backtrack=False))
    assert res.success and res.joined == (0,) and [s.segment for s in res.segments] == [0, 1]


def test_a_deeper_joint_re_solve_takes_in_earlier_segments(monkeypatch):
    from parkmind.ocp import sequential

    scene = builtin_scene("bay-reverse-01")
    plan = ManeuverPlan((PlanSegment(Pose(-3.0, 3.0, 0.0), "forward", "a"), PlanSegment(Pose(0.0, 3.0, 0.0), "forward", "b"),
                         PlanSegment(scene.goal, "reverse", "in")))
    fake = _FakeSegments(0.0)
    fake.anchor0 = plan.segments[0].anchor  # segment 1 solves from segment 0's end; segment 2 never alone
    chain = _FakeChain(fake, lambda n: n == 3)  # only segments 0-2 together
    monkeypatch.setattr(sequential, "solve_segment", fake)
    monkeypatch.setattr(sequential, "solve_chain", chain)
    monkeypatch.setattr(sequential, "validate", lambda *a, **k: SimpleNamespace(ok=True))
    monkeypatch.setattr(sequential, "compute_metrics", lambda *a, **k: None)
    res = solve_plan(scene, plan, PlanOptions(joint_depth=1))
    assert not res.success and res.failed_segment == 2 and chain.calls == [(1, 2)] and res.joined == (1,)
    chain.calls.clear()
    res = solve_plan(scene, plan, PlanOptions(joint_depth=2))
    assert res.success and chain.calls == [(1, 2), (0, 1, 2)] and res.joined == (1,)
    with pytest.raises(ValueError, match="joint_depth"):
        PlanOptions(joint_depth=-1)


def test_on_segment_reports_each_final_segment_result_in_order():
    seen = []
    res = solve_plan(SCENE, GOOD, on_segment=seen.append)
    assert [r.segment for r in seen] == [0, 1] and seen == list(res.segments)
    bad = ManeuverPlan((PlanSegment(SCENE.goal, "forward", "drive straight in"),))
    seen.clear()
    failed = solve_plan(SCENE, bad, on_segment=seen.append)
    assert not failed.success and seen == list(failed.segments) and not seen[-1].success
