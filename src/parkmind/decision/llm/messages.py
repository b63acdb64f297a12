"""The chat messages of the decision and the feedback LLM, built from the versioned templates.

Both :class:`~parkmind.decision.llm.openai_decider.OpenAIDecider` and
:class:`~parkmind.decision.llm.replay.ReplayDecider` build their requests here, so equal inputs
give byte-identical messages and therefore equal request hashes.

Conventions:

* every coordinate shown to the LLM is in the scene's **world** frame (``scene.to_world``):
  positions in metres with 3 decimals, headings in radians with 4 decimals (degrees alongside,
  rounded, for orientation only); the reply is converted back by
  :func:`parkmind.plan.schema.parse_plan`;
* the decision prompt is one system message and one user message. The user message is a plain
  string when no image is attached (text-only servers often reject content lists) and a list
  ``[{"type": "text", ...}, {"type": "image_url", "image_url": {"url": "data:image/png;base64,..."}}]``
  when it is;
* earlier attempts (their plans and feedback texts) are shown only when
  ``context.feedback_enabled``; without feedback the prompt differs from the first one only in
  the attempt number (the paper's "w/o failure feedback" ablation);
* the feedback prompt is text only.
"""

from __future__ import annotations

import base64
import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from parkmind.decision.base import DecisionContext, FailureEvidence
from parkmind.decision.llm.prompts import PromptTemplate, load_template
from parkmind.geometry import clearance_matrix, clearance_radius
from parkmind.plan.schema import MAX_SEGMENTS
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene

NEAR_DISTANCE = 3.0  # [m] obstacles within this footprint distance of start/goal are listed
IMAGE_SIZE_PX = 768  # [px] longer side of the scene image
FEEDBACK_MAX_WORDS = 150  # [-] length limit asked of the feedback LLM
Message = dict[str, Any]


@dataclass(frozen=True)
class PromptSet:
    """The three templates a request is built from (ids like ``decision.v1``)."""

    decision: PromptTemplate
    feedback: PromptTemplate
    scene: PromptTemplate

    @classmethod
    def load(cls, decision: str = "decision.v2", feedback: str = "feedback.v1", scene: str = "scene.v1") -> "PromptSet":
        return cls(load_template(decision), load_template(feedback), load_template(scene))

    def describe(self) -> dict:
        return {"decision": self.decision.describe(), "feedback": self.feedback.describe(), "scene": self.scene.describe()}


# -- number formatting -------------------------------------------------------------------------------
def fmt(value: float, digits: int = 3) -> str:
    """Fixed-point text of a finite number without a negative zero."""
    text = f"{float(value):.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def fmt_pose(pose: Pose) -> tuple[str, str, str]:
    return fmt(pose.x), fmt(pose.y), fmt(pose.theta, 4)


def fmt_points(scene: Scene, coords) -> str:
    pts = scene.world_xy(np.asarray(coords, dtype=float))
    return "[" + ", ".join(f"[{fmt(x)}, {fmt(y)}]" for x, y in pts) + "]"


def plan_text(plan: dict) -> str:
    """A plan dict (world frame) as compact, rounded JSON, one segment per line."""
    rows = []
    for seg in plan.get("segments", []):
        a = seg.get("anchor", [])
        anchor = [round(float(a[0]), 3), round(float(a[1]), 3), round(float(a[2]), 4)] if len(a) == 3 else a
        rows.append(json.dumps({"anchor": anchor, "mode": seg.get("mode"), "rationale": seg.get("rationale", "")},
                               ensure_ascii=False))
    return '{"segments": [\n  ' + ",\n  ".join(rows) + "\n]}"


# -- scene facts (shared by both prompts) ---------------------------------------------------------------
def vehicle_block(scene: Scene, t: PromptTemplate) -> str:
    v = scene.vehicle
    values = dict(length=fmt(v.length), width=fmt(v.width), wheelbase=fmt(v.wheelbase),
                  rear_overhang=fmt(v.rear_overhang), ahead=fmt(v.length - v.rear_overhang),
                  front_overhang=fmt(v.front_overhang), max_speed=fmt(v.max_speed, 2), max_accel=fmt(v.max_accel, 2))
    if v.kinematics == "diffdrive":
        return t.render("vehicle_diffdrive", max_yaw_rate=fmt(v.max_yaw_rate, 2), **values)
    return t.render("vehicle_bicycle", min_turning_radius=fmt(v.min_turning_radius), max_steer=fmt(v.max_steer, 4),
                    max_steer_deg=fmt(math.degrees(v.max_steer), 1), max_steer_rate=fmt(v.max_steer_rate, 2), **values)


def geometry_block(scene: Scene, t: PromptTemplate) -> str:
    x0, y0, x1, y1 = scene.bounds
    ox, oy = scene.origin
    obstacles = [t.render("obstacle", index=i, vertices=fmt_points(scene, list(o.exterior.coords)[:-1]))
                 for i, o in enumerate(scene.obstacles)]
    return t.render(
        "geometry", workspace=fmt_points(scene, list(scene.workspace.exterior.coords)[:-1]),
        xmin=fmt(x0 + ox), xmax=fmt(x1 + ox), ymin=fmt(y0 + oy), ymax=fmt(y1 + oy), count=len(scene.obstacles),
        obstacles="\n".join(obstacles) if obstacles else t.render("no_obstacles"),
    )


def _clearance_text(scene: Scene, row: np.ndarray, t: PromptTemplate) -> str:
    m = len(scene.obstacles)
    order = sorted(range(m), key=lambda j: (row[j], j))
    near = [j for j in order if row[j] <= NEAR_DISTANCE] or order[:1]
    items = [t.render("clearance_obstacle", index=j, value=fmt(row[j], 2)) for j in near]
    items.append(t.render("clearance_boundary", value=fmt(row[m], 2)))
    return ", ".join(items)


def poses_block(scene: Scene, t: PromptTemplate, rho_cap: float) -> str:
    rows = clearance_matrix(scene, np.array([scene.start.as_array(), scene.goal.as_array()]))
    lines = {}
    for k, (label, pose) in enumerate((("start", scene.start), ("goal", scene.goal))):
        x, y, th = fmt_pose(scene.to_world(pose))
        lines[label] = t.render("pose", label=label.capitalize(), x=x, y=y, theta=th,
                                degrees=fmt(math.degrees(pose.theta), 0), clearances=_clearance_text(scene, rows[k], t),
                                rho=fmt(clearance_radius(scene, pose, rho_cap), 2), rho_cap=fmt(rho_cap, 2))
    return t.render("poses", start=lines["start"], goal=lines["goal"])


# -- the decision prompt ----------------------------------------------------------------------------------
def image_data_uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _knowledge_block(context: DecisionContext, t: PromptTemplate) -> str:
    if not context.knowledge:
        return t.render("knowledge_none")
    none = "(none)"
    entries = []
    for item in context.knowledge:
        e = getattr(item, "entry", item)  # a retrieval result (with the matched predicates) or an entry
        values = dict(id=e.id, scene_description=e.scene_description or none,
                      allowed="; ".join(e.allowed) or none, forbidden="; ".join(e.forbidden) or none)
        if "$matched" in t.sections["knowledge_entry"]:
            values["matched"] = "; ".join(getattr(item, "matched", ())) or "(no conditions: applies everywhere)"
        entries.append(t.render("knowledge_entry", **values))
    return t.render("knowledge", entries="\n".join(entries))


def _history_block(context: DecisionContext, t: PromptTemplate) -> str:
    if not context.feedback_enabled or not context.history:
        return t.render("history_none")
    entries = []
    for j, (plan, feedback) in enumerate(context.history):
        text = feedback.text.strip() if feedback is not None and feedback.text.strip() else t.render("no_feedback")
        if plan is not None:
            entries.append(t.render("history_entry_plan", number=j + 1, plan=plan_text(plan), feedback=text))
        else:
            entries.append(t.render("history_entry_noplan", number=j + 1, feedback=text))
    return t.render("history", entries="\n\n".join(entries))


def decision_text(scene: Scene, context: DecisionContext, prompts: PromptSet, *, image: bool, rho_cap: float) -> str:
    """The text part of the decision user message."""
    d, s = prompts.decision, prompts.scene
    description = d.render("description", text=scene.description.strip()) if scene.description.strip() else ""
    task = d.render("task", scene_name=scene.name, family=scene.family, description=description,
                    attempt=context.attempt + 1, max_attempts=context.max_attempts)
    if not image:
        image_note = d.render("no_image")
    elif scene.origin != (0.0, 0.0):
        image_note = d.render("image_note_shifted", origin_x=fmt(scene.origin[0], 0), origin_y=fmt(scene.origin[1], 0))
    else:
        image_note = d.render("image_note")
    gx, gy, gth = fmt_pose(scene.to_world(scene.goal))
    return d.render(
        "user", task=task, vehicle=vehicle_block(scene, s), geometry=geometry_block(scene, s),
        poses=poses_block(scene, s, rho_cap), image_note=image_note, knowledge=_knowledge_block(context, d),
        history=_history_block(context, d),
        answer=d.render("answer", max_segments=MAX_SEGMENTS, goal_x=gx, goal_y=gy, goal_theta=gth),
    )


def build_decision_messages(scene: Scene, context: DecisionContext, prompts: PromptSet, *,
                            image_png: bytes | None, rho_cap: float) -> list[Message]:
    """System + user message of one decision request; ``image_png`` attaches the scene image."""
    text = decision_text(scene, context, prompts, image=image_png is not None, rho_cap=rho_cap)
    system = prompts.decision.render("system", max_segments=MAX_SEGMENTS)
    if image_png is None:
        user: Message = {"role": "user", "content": text}
    else:
        user = {"role": "user", "content": [
            {"type": "text", "text": text},
            {"type": "image_url", "image_url": {"url": image_data_uri(image_png)}},
        ]}
    return [{"role": "system", "content": system}, user]


# -- the feedback prompt ------------------------------------------------------------------------------------
def evidence_json(evidence: FailureEvidence) -> str:
    """The structured evidence without the plan and the attempt index (shown separately), as
    stable one-line JSON."""
    skip = ("plan", "attempt")  # shown separately (the attempt 1-based)
    data = {k: v for k, v in evidence.to_dict().items() if k not in skip and v not in (None, "", [], {})}
    data["rationales"] = {str(k): v for k, v in sorted(evidence.rationales.items())}
    return json.dumps(data, sort_keys=True, ensure_ascii=False, default=_jsonable)


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (set, frozenset, tuple)):
        return list(value)
    return str(value)


def build_feedback_messages(scene: Scene, evidence: FailureEvidence, description: str, prompts: PromptSet, *,
                            rho_cap: float, max_words: int = FEEDBACK_MAX_WORDS) -> list[Message]:
    """System + user message of one feedback request (text only). ``description`` is the
    deterministic :func:`parkmind.decision.evidence.describe_evidence` text."""
    f, s = prompts.feedback, prompts.scene
    sx, sy, sth = fmt_pose(scene.to_world(scene.start))
    gx, gy, gth = fmt_pose(scene.to_world(scene.goal))
    text = f.render(
        "user", geometry=geometry_block(scene, s), vehicle=vehicle_block(scene, s),
        start_x=sx, start_y=sy, start_theta=sth, goal_x=gx, goal_y=gy, goal_theta=gth,
        attempt=evidence.attempt + 1, plan=plan_text(evidence.plan) if evidence.plan else f.render("no_plan"),
        stage=evidence.stage, description=description, evidence=evidence_json(evidence),
    )
    return [{"role": "system", "content": f.render("system", max_words=max_words)}, {"role": "user", "content": text}]
