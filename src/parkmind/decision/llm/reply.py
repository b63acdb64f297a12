"""Turn an LLM reply into a checked :class:`~parkmind.plan.types.ManeuverPlan`, or into a precise
message for the next prompt.

Bad replies are normal input. :func:`check_reply` never raises on reply content; it returns a
:class:`ReplyCheck` whose ``status`` is one of

``ok``              a plan that passed :func:`parkmind.plan.schema.parse_plan` and the checks below;
``empty``           no text at all;
``refusal``         the server's ``refusal`` field, ``finish_reason == "content_filter"``, or a
                    reply without JSON that reads like a refusal;
``truncated``       ``finish_reason == "length"`` and no parsable plan;
``malformed_json``  no JSON object found, or it is not valid JSON;
``units_error``     headings beyond 2*pi in magnitude (degrees?) or positions far outside W
                    (centimetres? wrong frame?);
``schema_error``    :class:`~parkmind.errors.PlanFormatError` of ``parse_plan``: missing or
                    unknown fields, NaN, 0 or more than ``MAX_SEGMENTS`` segments, anchors outside
                    W, last anchor not the goal;
``collision``       an anchor footprint penetrates an obstacle or leaves W by more than
                    ``max_penetration`` (see below).

Anchors in collision. ``parse_plan`` lets footprint collisions through (the OCP decides), but the
LLM decider rejects an anchor whose footprint penetrates an obstacle or the workspace boundary by
more than ``max_penetration`` (default :data:`MAX_ANCHOR_PENETRATION`): such a segment cannot
end near its anchor, its OCP would fail after seconds of solving, and the exact penetration
depth with the escape translation (:func:`parkmind.geometry.signed_clearance`) is better
feedback than the solver's. Shallower overlaps go through to the OCP, whose terminal region
(radius at least ``r_min`` = 0.10 m) can absorb them; they are listed in ``notes``.

JSON extraction (:func:`extract_json`): ``<think>...</think>`` blocks of reasoning models are
dropped; then the whole reply if it is JSON; else the first fenced code block that holds a JSON
value (one with ``"segments"`` preferred); else the first balanced ``{...}`` that parses
(string- and escape-aware brace matching).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from shapely.geometry import Point

from parkmind import jsonio
from parkmind.errors import PlanFormatError
from parkmind.geometry import signed_clearance
from parkmind.plan.schema import MAX_SEGMENTS, anchor_problems, parse_plan
from parkmind.plan.types import ManeuverPlan
from parkmind.scene.scene import Scene

MAX_ANCHOR_PENETRATION = 0.05  # [m] deeper anchor overlaps are rejected before the OCP
HEADING_LIMIT = 2.0 * math.pi + 1e-6  # [rad] |theta| above this is taken for degrees
QUOTE_CHARS = 200  # [-] characters of a bad reply quoted in the error message

_THINK = re.compile(r"<think>.*?(</think>|\Z)", re.DOTALL | re.IGNORECASE)
_FENCE = re.compile(r"```[ \t]*([A-Za-z0-9_-]*)[^\n]*\n(.*?)(?:```|\Z)", re.DOTALL)
_REFUSAL = re.compile(
    r"\b(I can(?:no|')t|I cannot|I am unable|I'm unable|I am not able|I'm not able|I won't|I will not|"
    r"I'm sorry|I am sorry|sorry, but|as an AI|I must decline|cannot assist|can't assist|can't help|cannot help)\b",
    re.IGNORECASE,
)
ANSWER_HINT = ('Answer with one JSON object {"segments": [{"anchor": [x, y, theta], "mode": "forward" or "reverse", '
               '"rationale": "..."}]} and nothing else.')


@dataclass(frozen=True)
class ReplyCheck:
    """Outcome of checking one reply: ``plan`` if ``status == "ok"``, else ``error``."""

    status: str
    plan: ManeuverPlan | None = None
    error: str | None = None
    notes: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def strip_thinking(text: str) -> str:
    """``text`` without the ``<think>...</think>`` blocks of reasoning models (an unclosed one runs to the end)."""
    return _THINK.sub("", text)


def quote(text: str, limit: int = QUOTE_CHARS) -> str:
    """``text`` on one line, cut to ``limit`` characters, in double quotes (not escaped)."""
    flat = " ".join(text.split())
    return '"' + (flat if len(flat) <= limit else flat[:limit] + "...") + '"'


# -- extraction -------------------------------------------------------------------------------------------
def _balanced_objects(text: str):
    """Yield ``(start, end)`` of top-level balanced ``{...}`` spans; an unclosed one yields ``(start, None)``."""
    depth, start, in_str, esc = 0, None, False, False
    for i, ch in enumerate(text):
        if depth == 0:
            if ch == "{":
                depth, start, in_str, esc = 1, i, False, False
            continue
        if in_str:
            if esc:
                esc = False
            elif ch == "\\":
                esc = True
            elif ch == '"':
                in_str = False
            continue
        if ch == '"':
            in_str = True
        elif ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                yield start, i + 1
    if depth > 0:
        yield start, None


def _loads(text: str) -> tuple[Any, str | None]:
    try:
        return jsonio.loads(text), None
    except jsonio.JsonInputError as exc:
        return None, f"{exc.msg} at line {exc.lineno}, column {exc.colno}" if exc.syntax else exc.detail


def _prefer(found: list[Any]) -> Any:
    for value in found:
        if isinstance(value, dict) and "segments" in value:
            return value
    return found[0]


def extract_json(text: str) -> tuple[Any, str | None]:
    """The plan JSON value in ``text`` (see module docstring) and ``None``, or ``None`` and why not."""
    text = strip_thinking(text).strip()
    value, err = _loads(text)
    if err is None:
        return value, None
    fenced, first_error = [], None
    for m in _FENCE.finditer(text):
        body = m.group(2).strip()
        if not body:
            continue
        value, err = _loads(body)
        if err is None:
            fenced.append(value)
        elif first_error is None and (m.group(1).lower() in ("", "json") or body.startswith("{")):
            first_error = f"the code block is not valid JSON ({err})"
    if fenced:
        return _prefer(fenced), None
    found = []
    for start, end in _balanced_objects(text):
        if end is None:
            first_error = first_error or (f"the JSON object starting at character {start} is never closed "
                                          "(reply cut off, or unbalanced braces)")
            break
        value, err = _loads(text[start:end])
        if err is None:
            found.append(value)
        elif first_error is None:
            first_error = f"the object at character {start} is not valid JSON ({err})"
    if found:
        return _prefer(found), None
    return None, first_error or "the reply contains no JSON object"


# -- checks beyond the schema -------------------------------------------------------------------------------
def units_problems(data: Any, scene: Scene) -> list[str]:
    """Headings that look like degrees and positions that look like the wrong units or frame."""
    if not isinstance(data, dict) or not isinstance(data.get("segments"), list):
        return []
    x0, y0, x1, y1 = scene.bounds
    size = max(x1 - x0, y1 - y0)
    ox, oy = scene.origin
    out = []
    for i, seg in enumerate(data["segments"]):
        anchor = seg.get("anchor") if isinstance(seg, dict) else None
        if not (isinstance(anchor, list) and len(anchor) == 3):
            continue
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in anchor):
            continue
        x, y, th = (float(v) for v in anchor)
        if abs(th) > HEADING_LIMIT:
            out.append(f"segments[{i}].anchor: heading {th:g} is larger than 2*pi in magnitude; headings must be "
                       f"radians ({th:g} deg would be {math.radians(th):.4f} rad)")
        dist = scene.workspace.distance(Point(x - ox, y - oy))
        if dist > size:
            out.append(f"segments[{i}].anchor: position ({x:.3f}, {y:.3f}) is {dist:.1f} m from the workspace, more "
                       f"than its size ({size:.1f} m): positions must be metres in the world frame of the prompt "
                       "(wrong units or frame?)")
    return out


def collision_problems(plan: ManeuverPlan, scene: Scene, max_penetration: float) -> tuple[list[str], list[str]]:
    """``(rejections, notes)``: anchors whose footprint penetrates deeper than ``max_penetration``,
    and the shallower or non-moving ones (kept, for information)."""
    rejected, notes = [], []
    for i, seg in enumerate(plan.segments):
        c = signed_clearance(scene, seg.anchor)
        if c.value > 0.0 or (c.kind == "boundary" and c.value == 0.0):
            continue
        w = scene.to_world(seg.anchor)
        what = f"obstacles[{c.index}]" if c.kind == "obstacle" else "the workspace boundary"
        depth = -c.value
        if math.isinf(depth):
            text = (f"segments[{i}] anchor ({w.x:.3f}, {w.y:.3f}, {w.theta:.4f}): the vehicle fits nowhere in W at "
                    f"heading {w.theta:.4f}; change the heading")
        else:
            dx, dy = c.escape_translation
            text = (f"segments[{i}] anchor ({w.x:.3f}, {w.y:.3f}, {w.theta:.4f}): the footprint penetrates {what} "
                    f"by {depth:.3f} m; moving the anchor by ({dx:+.3f}, {dy:+.3f}) m would just clear it")
        (rejected if depth > max_penetration else notes).append(text)
    notes += [p for p in anchor_problems(plan, scene) if p.endswith("would not move")]
    return rejected, notes


# -- the whole check ------------------------------------------------------------------------------------------
def check_reply(content: str | None, scene: Scene, *, refusal: str | None = None, finish_reason: str | None = None,
                max_penetration: float = MAX_ANCHOR_PENETRATION) -> ReplyCheck:
    """Check one reply; see the module docstring for the statuses."""
    if refusal:
        return ReplyCheck("refusal", error=f"reply: the model refused to answer: {quote(refusal)}. This is a simulated "
                                           f"parking-planning task. {ANSWER_HINT}")
    text = content or ""
    if finish_reason == "content_filter":
        return ReplyCheck("refusal", error="reply: stopped by the server's content filter "
                                           f"(finish_reason=content_filter). {ANSWER_HINT}")
    if not text.strip():
        return ReplyCheck("empty", error=f"reply: empty. {ANSWER_HINT}")
    data, why = extract_json(text)
    if why is not None:
        if finish_reason == "length":
            return ReplyCheck("truncated", error=f"reply: cut off at the token limit (finish_reason=length) "
                                                 f"before the JSON was complete: {why}. Keep the rationales short. "
                                                 f"{ANSWER_HINT}")
        stripped = strip_thinking(text)
        if "{" not in stripped and _REFUSAL.search(stripped):
            return ReplyCheck("refusal", error=f"reply: no plan but what reads as a refusal: {quote(stripped)}. "
                                               f"This is a simulated parking-planning task. {ANSWER_HINT}")
        return ReplyCheck("malformed_json", error=f"reply: no plan could be read: {why}. The reply started "
                                                  f"with {quote(stripped)}. {ANSWER_HINT}")
    units = units_problems(data, scene)
    try:
        plan = parse_plan(data, scene, max_segments=MAX_SEGMENTS)
    except PlanFormatError as exc:
        if units:
            return ReplyCheck("units_error", error="reply: " + "; ".join(units) + f"; further: {exc}")
        return ReplyCheck("schema_error", error=f"reply: {exc}")
    if units:
        return ReplyCheck("units_error", error="reply: " + "; ".join(units))
    rejected, notes = collision_problems(plan, scene, max_penetration)
    if rejected:
        return ReplyCheck("collision", error="reply: anchors in collision (the footprint at every anchor must be "
                                             "inside W and clear of every obstacle): " + "; ".join(rejected),
                          notes=tuple(notes))
    return ReplyCheck("ok", plan=plan, notes=tuple(notes))
