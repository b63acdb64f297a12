"""Words: a rationale per segment, and the maneuver-level diagnosis of a failed attempt.

Rationales say what the segment does in the maneuver and why there (staging in open space, the
confined goal region kept for the final entry, a reorientation where the footprint has room),
with the numbers behind it (distances in metres, headings in degrees, clearances). The
diagnosis starts from :func:`parkmind.decision.evidence.describe_evidence` and adds which part
of the car hit what during which part of the maneuver, and what the next proposal changes.
"""

from __future__ import annotations

import math

import numpy as np

from parkmind.decision.base import FailureEvidence
from parkmind.decision.geometric.graph import GOAL, START, CandidatePlan, Graph
from parkmind.scene.pose import wrap_angle
from parkmind.scene.scene import Scene

OPEN = 0.5  # [m] footprint clearance from which a pose counts as "in open space"
CORNER = 0.6  # [m] a hit this close to two sides of the footprint is at a corner


def _mode(d: int) -> str:
    return "forward" if d > 0 else "reverse"


def _deg(rad: float) -> float:
    return abs(math.degrees(rad))


def _guess_text(step, clearance: float | None, margin: float) -> str:
    r = step.reach
    c = f"{clearance:.2f} m" if clearance is not None and math.isfinite(clearance) else "some"
    if r.feasible:
        return f"its one-gear guess ({r.length:.1f} m) keeps {c} clearance"
    if r.colliding <= 0.0 and r.intrusion > 0.0:
        return (f"its one-gear guess ({r.length:.1f} m) comes {r.intrusion:.2f} m closer than asked to the place "
                "of an earlier collision (the best the candidates allow)")
    if r.colliding <= 0.0:
        return (f"its one-gear guess ({r.length:.1f} m) passes closer than the {margin:.2f} m margin (closest "
                f"{c}): tight, for the OCP to widen")
    return (f"its one-gear guess ({r.length:.1f} m) overlaps the environment over {r.colliding:.1f} m of path, "
            "for the OCP to push clear")


def segment_rationales(scene: Scene, graph: Graph, plan: CandidatePlan, clearances: list[float | None] | None = None,
                       margin: float = 0.06) -> list[str]:
    """One rationale per segment of ``plan`` (``clearances``: exact smallest clearance of each
    segment's guess [m], if known; ``margin`` the required one)."""
    out = []
    steps = plan.steps
    goal_clear = float(graph.clearance[GOAL])
    final_mode = _mode(steps[-1].direction)
    for i, step in enumerate(steps):
        u = START if i == 0 else steps[i - 1].node
        v = step.node
        pu, pv = graph.poses[u], graph.poses[v]
        node = graph.nodes[v]
        dist = float(math.hypot(*(pv[:2] - pu[:2])))
        turn = _deg(wrap_angle(pv[2] - pu[2]))
        mode = _mode(step.direction)
        guess = _guess_text(step, None if clearances is None else clearances[i], margin)
        if v == GOAL:
            if len(steps) == 1:
                text = (f"{mode} straight to the goal in one sweep ({dist:.1f} m, heading change {turn:.0f} deg): "
                        f"no staging pose is needed; {guess}")
            else:
                confined = "the confined part" if goal_clear < OPEN else "the last part"
                where = " in open space" if graph.clearance[u] >= OPEN else ""
                text = (f"{mode} into the goal: the final entry is {confined} (goal footprint clearance "
                        f"{goal_clear:.2f} m), so it is a single {mode} sweep from a staging pose {dist:.1f} m out{where} "
                        f"(heading change {turn:.0f} deg); {guess}")
        else:
            clear = float(graph.clearance[v])
            to_goal = float(math.hypot(*(pv[:2] - graph.poses[GOAL, :2])))
            if node.source == "goal" and node.depth <= 1:
                text = (f"{mode} to a staging pose {to_goal:.1f} m from the goal (clearance {clear:.2f} m), found by "
                        f"driving out of the goal ({node.note}), so that the final {final_mode} entry is one sweep")
            elif node.source == "goal":
                text = (f"{mode} to step {node.depth} of the way out of the confined goal region, read backwards "
                        f"({node.note}; clearance {clear:.2f} m): the goal region only allows short back-and-forth moves")
            elif node.source == "start":
                text = f"{mode} out of the start ({node.note}) to a pose with clearance {clear:.2f} m"
            elif node.source == "maneuver":
                text = (f"{mode} to stop {node.depth} of a multi-point turn out of the start ({node.note}; clearance "
                        f"{clear:.2f} m): each stop is where the move before it ends, so every move is one sweep")
            elif node.source == "maneuver-goal":
                text = (f"{mode} to stop {node.depth} of a multi-point turn out of the goal, read backwards "
                        f"({node.note}; clearance {clear:.2f} m): the goal region only allows short back-and-forth moves")
            elif node.source == "pocket":
                text = (f"{mode} to shuffle stop {node.depth} out of the goal pocket, read backwards ({node.note}; "
                        f"clearance {clear:.2f} m): the slot only allows short moves that end close to the cars "
                        "in front and behind, each gaining a few degrees")
            elif node.source == "bridge":
                text = f"{mode} to a gear-change pose of a collision-free Reeds-Shepp maneuver ({node.note}; clearance {clear:.2f} m)"
            elif node.source == "shifted":
                text = f"{mode} to a revised staging pose, {node.note} (clearance {clear:.2f} m)"
            else:
                text = (f"{mode} to the open area ({node.openness:.1f} m from the nearest obstacle or wall, clearance "
                        f"{clear:.2f} m) and turn {turn:.0f} deg on the way: major heading changes belong where the "
                        "footprint has room")
            nxt = steps[i + 1].direction
            if nxt != step.direction:
                text += f"; stop and change to {_mode(nxt)} here"
            text += f"; {guess}"
        out.append(text)
    return out


def vehicle_part(scene: Scene, pose, point) -> str:
    """Which part of the footprint at ``pose`` is nearest to ``point`` (local frame): e.g.
    "front-left corner", "rear overhang", "right side"."""
    veh = scene.vehicle
    c, s = math.cos(pose[2]), math.sin(pose[2])
    dx, dy = point[0] - pose[0], point[1] - pose[1]
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    front, rear, hw = veh.length - veh.rear_overhang, -veh.rear_overhang, veh.half_width
    near_front, near_rear = lx > front - CORNER, lx < rear + CORNER
    near_side = abs(ly) > hw - CORNER * 0.5
    side = "left" if ly > 0 else "right"
    if near_front and near_side:
        return f"front-{side} corner"
    if near_rear and near_side:
        return f"rear-{side} corner"
    if lx > veh.wheelbase:
        return "front overhang"
    if lx < 0.0:
        return "rear overhang"
    return f"{side} side"


def diagnosis(scene: Scene, ev: FailureEvidence, base: str, revision_notes: list[str]) -> str:
    """``base`` (the plain description of the evidence) plus a maneuver-level reading."""
    from parkmind.decision.geometric.revise import hit_point, plan_anchors

    lines = [base, "", "Maneuver-level diagnosis:"]
    parsed = plan_anchors(scene, ev.plan)
    if ev.stage == "proposal" or parsed is None:
        lines.append("- No plan reached the optimiser; the next proposal is searched afresh.")
    else:
        gears, anchors = parsed
        n = len(gears)
        i = ev.failed_segment
        hits = []
        if ev.stage == "solve" and ev.worst and ev.worst.get("pose") is not None and ev.worst.get("kind") in ("obstacle", "boundary"):
            hits.append((i, ev.worst["pose"], ev.worst.get("obstacle"), ev.worst.get("edge"), ev.worst.get("amount")))
        for e in ev.validation_errors:
            if e.get("kind") in ("collision", "boundary") and e.get("pose") is not None:
                ob_ = e.get("obstacle") if e["kind"] == "collision" else None
                ed = e.get("obstacle") if e["kind"] == "boundary" else None
                hits.append((e.get("segment"), e["pose"], ob_, ed, e.get("amount")))
                break
        if i is not None and 0 <= i < n:
            role = ("the final entry into the goal" if i == n - 1 else
                    "the first move" if i == 0 else f"the move to staging pose {i}")
            lines.append(f"- Segment {i} is {role}, driven {_mode(gears[i])}.")
        for seg, wpose, obstacle, edge, amount in hits:
            pose = np.array([wpose[0] - scene.origin[0], wpose[1] - scene.origin[1], wpose[2]])
            point = hit_point(scene, pose, obstacle, edge)
            target = f"obstacle {obstacle}" if obstacle is not None else (
                f"workspace boundary edge {edge}" if edge is not None else "the workspace boundary")
            part = vehicle_part(scene, pose, point) if point is not None else "footprint"
            text = f"- The {part} sweeps into {target}"
            if seg is not None and 0 <= seg < n:
                start = scene.start.as_array() if seg == 0 else anchors[seg - 1]
                done = _deg(wrap_angle(pose[2] - start[2]))
                total = _deg(wrap_angle(anchors[seg][2] - start[2]))
                text += f" {done:.0f} deg into a {total:.0f} deg heading change"
            if amount is not None:
                text += f" (short of the margin by {float(amount):.2f} m)"
            lines.append(text + ".")
        if ev.stage == "solve" and ev.segment_status in ("terminal_region_missed", "max_iter", "solver_failed") and not hits:
            lines.append("- The segment cannot reach its anchor in one gear from where the previous one ended: "
                         "the anchor is too far round for a single sweep.")
    if revision_notes:
        lines.append("Revision for the next attempt:")
        lines.extend(f"- {note}" for note in revision_notes)
    return "\n".join(lines)
