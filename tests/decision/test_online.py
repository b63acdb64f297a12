"""The online loop with scripted deciders: attempts, feedback, ablation switch, robustness."""

from __future__ import annotations

import math

import pytest

from parkmind.decision.base import Decider, DecisionContext, Feedback, Proposal
from parkmind.decision.evidence import describe_evidence
from parkmind.decision.online import OnlineOptions, run_online
from parkmind.errors import ConfigError
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene import Pose
from parkmind.scene.builtin import builtin_scene

SCENE = builtin_scene("bay-reverse-01")
GOOD = ManeuverPlan((
    PlanSegment(Pose(6.0, 3.5, 0.5), "forward", "pull past the bay, nose toward the far wall"),
    PlanSegment(SCENE.goal, "reverse", "reverse into the bay"),
))
# Driving forward straight into a bay whose goal faces out is kinematically impossible in one gear.
BAD = ManeuverPlan((PlanSegment(SCENE.goal, "forward", "drive straight in"),))


class Scripted(Decider):
    """Answers from a list; records the contexts it saw."""

    name = "scripted"

    def __init__(self, answers):
        self.answers = list(answers)
        self.contexts: list[DecisionContext] = []
        self.feedback_calls = 0

    def propose(self, scene, context):
        self.contexts.append(context)
        answer = self.answers[min(context.attempt, len(self.answers) - 1)]
        if isinstance(answer, Exception):
            raise answer
        if answer is None:
            return Proposal(plan=None, error="reply was not JSON")
        return Proposal(plan=answer)

    def feedback(self, scene, evidence, context):
        self.feedback_calls += 1
        return Feedback(text="DIAG: " + describe_evidence(evidence), evidence=evidence)


def test_first_good_plan_validates_in_one_attempt():
    dec = Scripted([GOOD])
    res = run_online(SCENE, dec)
    assert res.success and res.status == "validated"
    assert len(res.attempts) == 1 and res.attempts[0].success
    d = res.to_dict(SCENE)
    assert d["success"] and d["planner"] == "se-llm-ocp" and d["decider"]["name"] == "scripted"
    assert len(d["attempts"]) == 1 and d["trajectory"] is not None and d["validation"]["ok"]


def test_bad_then_good_passes_feedback_to_second_proposal():
    dec = Scripted([BAD, GOOD])
    res = run_online(SCENE, dec)
    assert res.success and len(res.attempts) == 2
    first = res.attempts[0]
    assert not first.success and first.evidence is not None and first.evidence.stage in ("solve", "validate")
    ctx = dec.contexts[1]
    assert ctx.attempt == 1 and ctx.history[0][1] is not None
    assert ctx.history[0][1].text.startswith("DIAG: Attempt 1 failed")
    assert ctx.history[0][0]["segments"][0]["mode"] == "forward"


def test_no_feedback_ablation_keeps_budget_but_sends_no_diagnosis():
    dec = Scripted([BAD, BAD, BAD])
    res = run_online(SCENE, dec, OnlineOptions(feedback=False))
    assert not res.success and res.status == "attempts_exhausted"
    assert len(res.attempts) == 3 and dec.feedback_calls == 0
    assert all(fb is None for _, fb in dec.contexts[2].history)
    assert res.attempts[-1].evidence is not None  # evidence is kept for offline knowledge revision


def test_proposal_failures_and_decider_exceptions_are_failed_attempts():
    dec = Scripted([None, RuntimeError("boom"), GOOD])
    res = run_online(SCENE, dec)
    assert res.success and len(res.attempts) == 3
    assert res.attempts[0].evidence.stage == "proposal" and "not JSON" in res.attempts[0].evidence.message
    assert "RuntimeError: boom" in res.attempts[1].proposal.error and "Traceback" in res.attempts[1].error
    assert "RuntimeError" in res.to_dict(SCENE)["attempts"][1]["proposal_error"]


def test_all_attempts_without_plan_give_a_complete_json():
    res = run_online(SCENE, Scripted([None]), OnlineOptions(max_attempts=2))
    d = res.to_dict(SCENE)
    assert not d["success"] and d["trajectory"] is None and len(d["attempts"]) == 2
    assert d["message"] == "reply was not JSON"


def test_attempt_budget_is_validated():
    with pytest.raises(ConfigError):
        OnlineOptions(max_attempts=0)


def test_evidence_names_segment_and_mode():
    res = run_online(SCENE, Scripted([BAD]), OnlineOptions(max_attempts=1))
    ev = res.attempts[0].evidence
    text = describe_evidence(ev)
    assert ev.failed_segment == 0 and "segment 0 (forward" in text
    assert ev.rationales == {0: "drive straight in"} and "drive straight in" in text
    assert math.isfinite(res.timing["total"])


def test_evidence_says_where_a_later_segment_started():
    # segment 0 solves (ending somewhere in its terminal region), segment 1 then drives forward
    # into a bay whose goal faces out: impossible in one gear
    plan = ManeuverPlan((GOOD.segments[0], PlanSegment(SCENE.goal, "forward", "drive straight in")))
    res = run_online(SCENE, Scripted([plan]), OnlineOptions(max_attempts=1))
    ev = res.attempts[0].evidence
    assert ev.failed_segment == 1 and ev.start_pose is not None
    end = res.attempts[0].result.segments[0].final_state
    ox, oy = SCENE.origin
    assert ev.start_pose == pytest.approx((end[0] + ox, end[1] + oy, end[2]))
    dpos, dth = ev.start_offset
    g0 = res.attempts[0].result.grounded[0]
    assert dpos == pytest.approx(math.hypot(end[0] - g0.anchor.x, end[1] - g0.anchor.y))
    assert dpos <= g0.radius + 1e-3 and dth <= g0.heading_tol + 1e-3
    assert "where segment 0 ended" in describe_evidence(ev)
    bad = run_online(SCENE, Scripted([BAD]), OnlineOptions(max_attempts=1)).attempts[0].evidence
    assert bad.failed_segment == 0 and bad.start_pose is None and bad.start_offset is None


def test_progress_events_follow_the_attempts():
    events = []
    res = run_online(SCENE, Scripted([None, BAD, GOOD]), progress=events.append)
    assert res.success and len(res.attempts) == 3
    kinds = [e["event"] for e in events]
    assert kinds == ["attempt_started", "proposal", "attempt_finished",
                     "attempt_started", "proposal", "segment_solved", "attempt_finished",
                     "attempt_started", "proposal", "segment_solved", "segment_solved", "attempt_finished"]
    assert [e["attempt"] for e in events if e["event"] == "attempt_started"] == [0, 1, 2]
    first, second, third = (e for e in events if e["event"] == "proposal")
    assert first["plan"] is None and first["error"] == "reply was not JSON"
    assert [s["rationale"] for s in third["plan"]["segments"]] == [s.rationale for s in GOOD.segments]
    failed = [e for e in events if e["event"] == "attempt_finished"][1]
    assert failed["success"] is False and failed["status"] == "segment_failed" and failed["feedback"].startswith("DIAG: ")
    solved = [e for e in events if e["event"] == "segment_solved"][1:]
    assert [(e["segment"], e["segments"], e["success"]) for e in solved] == [(0, 2, True), (1, 2, True)]
    assert solved[-1]["trajectory"]["x"] == res.final.segments[-1].trajectory.to_dict(SCENE.origin)["x"]
    assert events[-1] == {"event": "attempt_finished", "attempt": 2, "success": True, "status": "validated",
                          "message": res.final.message, "feedback": None}
