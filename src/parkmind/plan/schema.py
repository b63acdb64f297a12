"""The plan file / LLM reply schema and its conversion to :class:`~parkmind.plan.types.ManeuverPlan`.

A plan is JSON in the scene's *world* frame (metres, radians)::

    {"segments": [{"anchor": [x, y, theta], "mode": "reverse", "rationale": "..."}, ...]}

:func:`parse_plan` checks the structure with the pydantic models :class:`PlanModel` /
:class:`PlanSegmentModel` (strict numbers: no strings, no booleans, no NaN/inf; unknown keys are
rejected so that typos do not pass silently), then checks the plan against the scene:

* 1 to :data:`MAX_SEGMENTS` segments for an LLM reply, up to :data:`MAX_SEGMENTS_EXTENDED` for a
  plan file or result (the embedded decider's cap may be raised by knowledge);
* every anchor position ``(x, y)`` lies in the workspace W (closed polygon);
* the last anchor is the goal: within :data:`GOAL_POSITION_TOL` and :data:`GOAL_HEADING_TOL`
  (wrapped difference); it is then snapped to the goal exactly.

Anchors whose *footprint* collides are not format errors: such a plan reaches the OCP, fails
there with a diagnosis, and :func:`anchor_problems` describes the problem for feedback.
Headings are kept as written (not wrapped); every consumer compares headings wrapped.
Errors are :class:`~parkmind.errors.PlanFormatError` whose message names the source, the segment
index and the field, e.g. ``plan.json: segments[1].mode: must be 'forward' or 'reverse', got 'back'``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError
from shapely.geometry import Point

from parkmind import jsonio
from parkmind.errors import PlanFormatError
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene.pose import Pose, wrap_angle
from parkmind.scene.scene import Scene

MAX_SEGMENTS = 8  # [-] longest plan an LLM may propose (the paper's plans have 1-4 segments)
MAX_SEGMENTS_EXTENDED = 12  # [-] longest plan of any source: knowledge may raise the embedded decider's cap to it
GOAL_POSITION_TOL = 0.05  # [m] last anchor vs goal position; within it the anchor is snapped
GOAL_HEADING_TOL = math.radians(1.0)  # [rad] last anchor vs goal heading (wrapped)
MAX_ERRORS_REPORTED = 6  # [-] structural problems listed in one PlanFormatError message

FiniteNumber = Annotated[float, Strict(), Field(allow_inf_nan=False)]


class PlanSegmentModel(BaseModel):
    """One segment as written in a plan file or an LLM reply (world frame)."""

    model_config = ConfigDict(extra="forbid")

    anchor: Annotated[list[FiniteNumber], Field(min_length=3, max_length=3)] = Field(
        description="terminal pose [x, y, theta] of the segment: metres, metres, radians (world frame)"
    )
    mode: Literal["forward", "reverse"] = Field(description="direction of travel during the segment")
    rationale: Annotated[str, Strict()] = Field(default="", description="why the segment moves this way")


class PlanModel(BaseModel):
    """A whole maneuver plan: ordered segments, the last one ends at the goal."""

    model_config = ConfigDict(extra="forbid")

    segments: Annotated[list[PlanSegmentModel], Field(min_length=1, max_length=MAX_SEGMENTS_EXTENDED)]


def plan_json_schema(max_segments: int = MAX_SEGMENTS) -> dict:
    """JSON schema of a plan (for LLM structured output or documentation), at most
    ``max_segments`` segments (an LLM's cap by default)."""
    schema = PlanModel.model_json_schema()
    schema["properties"]["segments"]["maxItems"] = max_segments
    return schema


# -- error messages ------------------------------------------------------------------------------
def _loc_to_field(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "plan"


def _describe(err: dict) -> str:
    kind, loc, value = err["type"], tuple(err["loc"]), err.get("input")
    last = loc[-1] if loc else None
    if kind == "model_type" and not loc:
        return 'plan must be a JSON object {"segments": [...]}'
    if loc == ("segments",):
        if kind == "too_short":
            return "must contain at least one segment"
        if kind == "too_long":
            return f"has {len(value)} segments; at most MAX_SEGMENTS_EXTENDED = {MAX_SEGMENTS_EXTENDED} are allowed"
        if kind == "list_type":
            return f"must be a list of segment objects, got {type(value).__name__}"
    if kind == "extra_forbidden":
        allowed = "segments" if len(loc) == 1 else "anchor, mode, rationale"
        return f"unknown field (allowed: {allowed})"
    if kind == "missing":
        return "is required"
    if kind in ("model_type", "dict_type"):
        return f"must be an object with anchor, mode and rationale, got {value!r}"
    if last == "anchor" or (len(loc) >= 2 and loc[-2] == "anchor"):
        if kind == "finite_number":
            return f"must be a finite number, got {value!r}"
        if kind == "float_type" and isinstance(last, int):
            return f"must be a number, got {value!r}"
        return f"must be [x, y, theta] (metres, metres, radians), got {value!r}"
    if last == "mode":
        return f"must be 'forward' or 'reverse', got {value!r}"
    if last == "rationale":
        return f"must be a string, got {value!r}"
    return f"{err['msg']} (got {value!r})"


def _error(problems: list[str], source: str | None) -> PlanFormatError:
    shown = problems[:MAX_ERRORS_REPORTED]
    more = len(problems) - len(shown)
    text = "; ".join(shown) + (f"; and {more} more problem(s)" if more > 0 else "")
    return PlanFormatError(f"{source}: {text}" if source else text)


# -- public API ----------------------------------------------------------------------------------
def parse_plan(data: Any, scene: Scene, *, source: str | None = None,
               max_segments: int = MAX_SEGMENTS_EXTENDED) -> ManeuverPlan:
    """Validate a plan given as a dict (or JSON text) in world coordinates and return it in the
    scene's local frame, the last anchor snapped to the goal. ``max_segments``: the longest plan
    accepted (plan files and results: :data:`MAX_SEGMENTS_EXTENDED`; LLM replies:
    :data:`MAX_SEGMENTS`).

    Raises :class:`PlanFormatError` listing every structural problem (up to
    :data:`MAX_ERRORS_REPORTED`) with its segment index and field.
    """
    if isinstance(data, (str, bytes, bytearray)):
        try:
            data = jsonio.loads(data)
        except jsonio.JsonInputError as exc:
            detail = f"not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})" if exc.syntax else exc.detail
            raise _error([detail], source) from None
    try:
        model = PlanModel.model_validate(data)
    except ValidationError as exc:
        raise _error([f"{_loc_to_field(e['loc'])}: {_describe(e)}" for e in exc.errors()], source) from None

    if len(model.segments) > max_segments:
        raise _error([f"segments: has {len(model.segments)} segments; at most MAX_SEGMENTS = {max_segments} are "
                      "allowed"], source)
    ox, oy = scene.origin
    segments: list[PlanSegment] = []
    problems: list[str] = []
    for i, seg in enumerate(model.segments):
        x, y, th = seg.anchor
        local = Pose(x - ox, y - oy, th)
        if not scene.workspace.covers(Point(local.x, local.y)):
            problems.append(
                f"segments[{i}].anchor: position ({x:.3f}, {y:.3f}) lies outside the workspace W "
                f"(world bounds {_world_bounds(scene)}); anchors are reference-point poses inside W"
            )
        segments.append(PlanSegment(anchor=local, mode=seg.mode, rationale=seg.rationale))

    last = len(segments) - 1
    goal = scene.goal
    dpos = segments[last].anchor.distance_to(goal)
    dth = abs(wrap_angle(segments[last].anchor.theta - goal.theta))
    if dpos > GOAL_POSITION_TOL or dth > GOAL_HEADING_TOL:
        g = scene.to_world(goal)
        problems.append(
            f"segments[{last}].anchor: the last anchor must be the goal ({g.x:.3f}, {g.y:.3f}, {g.theta:.4f}) "
            f"within {GOAL_POSITION_TOL} m and {math.degrees(GOAL_HEADING_TOL):.1f} deg; it is {dpos:.3f} m and "
            f"{math.degrees(dth):.1f} deg away. End the plan with a segment whose anchor is the goal"
        )
    if problems:
        raise _error(problems, source)
    segments[last] = PlanSegment(anchor=goal, mode=segments[last].mode, rationale=segments[last].rationale)
    return ManeuverPlan(segments=tuple(segments))


def load_plan(path: str | Path, scene: Scene) -> ManeuverPlan:
    """Read and validate a plan JSON file (see :func:`parse_plan`)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise PlanFormatError(f"{path}: cannot read plan file ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise PlanFormatError(f"{path}: plan file is not UTF-8 text") from None
    return parse_plan(text, scene, source=str(path))


def plan_to_dict(plan: ManeuverPlan, scene: Scene) -> dict:
    """JSON-ready plan in world coordinates (the inverse of :func:`parse_plan`)."""
    segments = []
    for seg in plan.segments:
        w = scene.to_world(seg.anchor)
        segments.append({"anchor": [w.x, w.y, w.theta], "mode": seg.mode, "rationale": seg.rationale})
    return {"segments": segments}


def anchor_problems(plan: ManeuverPlan, scene: Scene) -> list[str]:
    """Human-readable reasons why anchors are doubtful (empty if none): footprint outside W or
    overlapping an obstacle, or a segment that does not move. These are not format errors; the
    OCP decides, but the messages help a planner (or an LLM) revise the plan."""
    out: list[str] = []
    previous = scene.start
    for i, seg in enumerate(plan.segments):
        w = scene.to_world(seg.anchor)
        where = f"segments[{i}] anchor ({w.x:.3f}, {w.y:.3f}, {w.theta:.3f})"
        for problem in scene.pose_violations(seg.anchor):
            out.append(f"{where}: {problem}")
        if seg.anchor.distance_to(previous) < 1e-3 and seg.anchor.heading_error(previous) < 1e-3:
            label = "the start pose" if i == 0 else f"the anchor of segments[{i - 1}]"
            out.append(f"{where}: equals {label}; the segment would not move")
        previous = seg.anchor
    return out


def _world_bounds(scene: Scene) -> str:
    x0, y0, x1, y1 = scene.bounds
    ox, oy = scene.origin
    return f"x {x0 + ox:.2f}..{x1 + ox:.2f}, y {y0 + oy:.2f}..{y1 + oy:.2f}"
