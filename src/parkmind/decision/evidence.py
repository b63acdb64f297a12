"""Failure evidence from an attempt, and a deterministic description of it.

:func:`evidence_from_result` turns a :class:`~parkmind.ocp.sequential.PlanResult` into the
structured :class:`~parkmind.decision.base.FailureEvidence` the feedback step reads;
:func:`evidence_from_proposal` does the same for a proposal without a usable plan.
:func:`describe_evidence` writes the evidence as plain sentences (world frame): the geometric
decider's diagnosis starts from it, and the LLM decider falls back to it if its feedback call
fails.
"""

from __future__ import annotations

import math

from parkmind.decision.base import FailureEvidence, Proposal
from parkmind.ocp.grounding import terminal_errors
from parkmind.ocp.sequential import PlanResult
from parkmind.plan.schema import plan_to_dict
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene

MAX_VALIDATION_ERRORS = 6  # validation errors quoted in a description


def evidence_from_proposal(attempt: int, proposal: Proposal) -> FailureEvidence:
    """Evidence of an attempt whose decision step produced no usable plan."""
    return FailureEvidence(attempt=attempt, stage="proposal", message=proposal.error or "no plan was proposed")


def evidence_from_result(attempt: int, result: PlanResult, scene: Scene) -> FailureEvidence:
    """Evidence of an attempt whose plan was solved (and failed to solve or to validate)."""
    plan = plan_to_dict(result.plan, scene)
    origin = scene.origin
    if result.status == "segment_failed":
        seg = result.segments[-1]
        d = seg.diagnostics
        worst = None if d.worst is None else d.worst.to_dict(origin)
        i = result.failed_segment
        start_pose = start_offset = None
        if i:  # segments 0..i were solved: segments[-2] is segment i - 1
            x, y, th = (float(v) for v in result.segments[-2].final_state[:3])
            start_pose = (x + origin[0], y + origin[1], th)
            start_offset = terminal_errors(Pose(x, y, th), result.grounded[i - 1])
        return FailureEvidence(
            attempt=attempt, stage="solve", message=d.summary or f"segment {i} failed: {seg.status}", plan=plan,
            failed_segment=i, segment_status=seg.status, worst=worst, segment_summary=d.summary,
            terminal_reached=d.terminal_reached, terminal_position_error=d.terminal_position_error,
            terminal_heading_error=d.terminal_heading_error,
            rationales={i: result.plan.segments[i].rationale},
            start_pose=start_pose, start_offset=start_offset,
        )
    errors = tuple(e.to_dict(origin) for e in (result.validation.errors if result.validation else ()))
    failed = sorted({e["segment"] for e in errors if e.get("segment") is not None})
    return FailureEvidence(
        attempt=attempt, stage="validate",
        message=result.validation.summary() if result.validation else result.status, plan=plan,
        failed_segment=failed[0] if failed else None, validation_errors=errors,
        rationales={i: result.plan.segments[i].rationale for i in failed if i < len(result.plan.segments)},
    )


def _pose(p) -> str:
    return "n/a" if p is None else f"({p[0]:.2f}, {p[1]:.2f}, {math.degrees(p[2]):.0f} deg)"


def _against(worst: dict) -> str:
    if worst.get("obstacle") is not None:
        return f"obstacle {worst['obstacle']}"
    if worst.get("edge") is not None:
        return f"workspace boundary edge {worst['edge']}"
    return "the environment"


def describe_evidence(ev: FailureEvidence) -> str:
    """Plain-language description of the evidence (world frame, metres and degrees)."""
    head = f"Attempt {ev.attempt + 1} failed"
    if ev.stage == "proposal":
        return f"{head} before optimisation: {ev.message}"
    lines = []
    if ev.stage == "solve":
        i = ev.failed_segment
        mode = ev.plan["segments"][i]["mode"] if ev.plan else "?"
        anchor = ev.plan["segments"][i]["anchor"] if ev.plan else None
        lines.append(f"{head}: segment {i} ({mode} to anchor {_pose(anchor)}) could not be solved "
                     f"(status {ev.segment_status}).")
        w = ev.worst
        if w and w.get("kind") in ("obstacle", "boundary"):
            lines.append(f"Most violated constraint: footprint clearance against {_against(w)} at step {w.get('step')} "
                         f"(t = {w.get('time') or 0.0:.1f} s), pose {_pose(w.get('pose'))}: short of the required "
                         f"margin by {w.get('amount') or 0.0:.3f} m (clearance {w.get('clearance') or 0.0:.3f} m).")
        elif w:
            lines.append(f"Most violated constraint: {w.get('kind')} by {w.get('amount') or 0.0:.3g} {w.get('unit', '')}"
                         + (f" ({w['detail']})" if w.get("detail") else "") + ".")
        if ev.terminal_reached is False:
            lines.append(f"The segment did not reach its terminal region: position error "
                         f"{ev.terminal_position_error or 0.0:.2f} m, heading error "
                         f"{math.degrees(ev.terminal_heading_error or 0.0):.1f} deg.")
        if ev.start_offset is not None:
            dpos, dth = ev.start_offset
            lines.append(f"It started at {_pose(ev.start_pose)}, where segment {i - 1} ended: {dpos:.3f} m and "
                         f"{math.degrees(dth):.1f} deg from that segment's anchor (inside its terminal region).")
    else:
        lines.append(f"{head}: every segment solved but the assembled trajectory failed validation "
                     f"({len(ev.validation_errors)} error(s)).")
        for e in ev.validation_errors[:MAX_VALIDATION_ERRORS]:
            lines.append(f"- {e['kind']} in segment {e.get('segment')}: {e.get('message')}")
    for i, rationale in sorted(ev.rationales.items()):
        if rationale:
            lines.append(f"Rationale of failed segment {i}: \"{rationale}\"")
    return "\n".join(lines)
