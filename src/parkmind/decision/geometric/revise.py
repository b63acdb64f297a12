"""Reading the evidence of failed attempts: penalties, hot spots and shifted anchors for the next search.

Everything is derived from the decision context on every call (no hidden state), so the same
scene and context always give the same proposal. Per earlier attempt, with its plan (world frame)
and, when feedback is enabled, its :class:`~parkmind.decision.base.FailureEvidence`:

* the plan itself is **banned** (same gears and every intermediate anchor within
  ``similar_position`` / ``similar_heading``): a later attempt never repeats it, with or
  without feedback; without feedback its anchors are also penalised (``NO_FEEDBACK_COST``) so the
  next proposal is the next candidate of the ranking, not a near copy;
* a **collision** (solver worst violation against an obstacle or the boundary, or a validator
  collision/boundary error) becomes a :class:`~.reach.HotSpot` at the environment point the
  footprint hit: later footprints nearby keep from it what the failed segment's guess kept there
  (at least ``edge_margin``) plus the shortfall and ``hotspot_extra`` (at most ``hotspot_max``),
  which gives the named obstacle more room; the anchors at both ends
  of the failed segment are also offered **shifted away** from the hot spot by the shortfall
  plus ``hotspot_extra`` (times ``shift_steps``) and the original anchors are penalised;
* a segment that **missed its terminal region** (or stopped on iterations / solver failure), or
  that collided where its heading had already turned more than ``SHARP_TURN`` from both ends,
  has its direct connection banned: the search has to add a staging pose in between;
* a failed **final** segment makes its entry mode cost ``mode_switch_cost`` more (switch the
  final entry mode if the other one works) and bans that final connection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely

from parkmind.decision.base import DecisionContext, FailureEvidence
from parkmind.decision.geometric.candidates import Candidate
from parkmind.decision.geometric.graph import Penalties
from parkmind.decision.geometric.options import GeometricOptions
from parkmind.decision.geometric.reach import Connector, FreeSpace, HotSpot, point_rect_distance
from parkmind.geometry.cspace import scene_index
from parkmind.geometry.footprint import footprint
from parkmind.ocp.sequential import BACKTRACK_HEADING, BACKTRACK_POS  # a start this far off blames the previous segment
from parkmind.scene.pose import wrap_angle
from parkmind.scene.scene import Scene

SHARP_TURN = math.radians(30.0)  # [rad] heading already turned at a collision that asks for a staging pose
NO_FEEDBACK_COST = 8.0  # [m] penalty of reusing an anchor of an earlier plan when no feedback came back
FAILED_ANCHOR_COST = 10.0  # [m] penalty of reusing an anchor at either end of a failed segment
EXACT_POSITION = 0.20  # [m] "the same anchor" for the penalties above ...
EXACT_HEADING = math.radians(6.0)  # [rad] ... and its heading
NO_PROGRESS = ("terminal_region_missed", "max_iter", "solver_failed")


@dataclass
class Revision:
    """What the earlier attempts change for the next search."""

    penalties: Penalties
    extra: list[Candidate] = field(default_factory=list)  # shifted anchors
    notes: list[str] = field(default_factory=list)  # what was revised and why, in words
    shifted_from: dict[int, str] = field(default_factory=dict)  # index into extra -> reason


def _local_pose(scene: Scene, world) -> np.ndarray:
    return np.array([world[0] - scene.origin[0], world[1] - scene.origin[1], world[2]], dtype=float)


def plan_anchors(scene: Scene, plan: dict | None) -> tuple[tuple[int, ...], np.ndarray] | None:
    """Gears and local anchors ``(N, 3)`` of a plan dict (world frame), or None."""
    try:
        segs = plan["segments"]
        gears = tuple(1 if s["mode"] == "forward" else -1 for s in segs)
        anchors = np.array([_local_pose(scene, s["anchor"]) for s in segs], dtype=float)
        return gears, anchors
    except (KeyError, TypeError, ValueError, IndexError):
        return None


def hit_point(scene: Scene, pose: np.ndarray, obstacle: int | None, edge: int | None) -> np.ndarray | None:
    """The environment point a footprint at ``pose`` hit (or came closest to): inside an overlap
    its centroid, else the nearest point of the obstacle (or the boundary edge, or whole W)."""
    fp = footprint(scene.vehicle, pose)
    if obstacle is not None and 0 <= obstacle < len(scene.obstacles):
        target = scene.obstacles[obstacle]
        overlap = fp.intersection(target)
        if not overlap.is_empty and overlap.area > 1e-9:
            c = overlap.centroid
            return np.array([c.x, c.y])
    else:
        outside = fp.difference(scene.workspace)
        if not outside.is_empty and outside.area > 1e-9:
            c = outside.centroid
            return np.array([c.x, c.y])
        idx = scene_index(scene)
        if edge is not None and 0 <= edge < len(idx.edge_lines):
            target = idx.edge_lines[edge]
        else:
            target = idx.workspace_boundary
    line = shapely.shortest_line(target, fp)
    if line is None or line.is_empty:
        return None
    return np.asarray(line.coords)[0]


class Reviser:
    """Builds the :class:`Revision` of one decision context."""

    def __init__(self, scene: Scene, free: FreeSpace, options: GeometricOptions, connector: Connector | None = None):
        self.scene = scene
        self.free = free
        self.o = options
        self.connector = connector or Connector(free, options.radius_factors, options.sample_spacing, options.hermite)

    def revision(self, context: DecisionContext) -> Revision:
        o = self.o
        pen = Penalties(similar_position=o.similar_position, similar_heading=o.similar_heading)
        rev = Revision(pen)
        for k, (plan, fb) in enumerate(context.history):
            parsed = plan_anchors(self.scene, plan)
            ev = fb.evidence if (fb is not None and context.feedback_enabled) else None
            if parsed is not None:
                gears, anchors = parsed
                pen.banned_plans.append((gears, anchors[:-1]))
                if ev is None:
                    for a in anchors[:-1]:
                        pen.node_penalty.append((a, o.similar_position, o.similar_heading, NO_FEEDBACK_COST))
                    rev.notes.append(f"attempt {k + 1}: no feedback; its plan ({_gear_text(gears)}) is not repeated "
                                     "and its staging poses are avoided")
            if ev is not None and parsed is not None:
                self._read(ev, parsed, rev, k)
            elif ev is not None:
                rev.notes.append(f"attempt {k + 1}: {ev.stage} failure without a plan ({ev.message[:80]})")
        return rev

    # -- one attempt --------------------------------------------------------------------------
    def _read(self, ev: FailureEvidence, parsed, rev: Revision, k: int) -> None:
        gears, anchors = parsed
        if ev.stage == "solve" and ev.failed_segment is not None:
            i = int(ev.failed_segment)
            w = ev.worst or {}
            hot = None
            if w.get("kind") in ("obstacle", "boundary") and w.get("pose") is not None:
                hot = self._hotspot(_local_pose(self.scene, w["pose"]), w.get("obstacle"), w.get("edge"),
                                    float(w.get("amount") or 0.0), f"attempt {k + 1}, segment {i}",
                                    self._guess(i, gears, anchors))
            drift = (hot is None and ev.segment_status in NO_PROGRESS and ev.start_offset is not None
                     and (ev.start_offset[0] > BACKTRACK_POS or ev.start_offset[1] > BACKTRACK_HEADING))
            if drift:
                self._drifted(rev, k, i, gears, anchors, ev.start_offset)
            else:
                self._segment_failed(rev, k, i, gears, anchors, hot, ev.segment_status or "", w)
        elif ev.stage == "validate":
            by_segment: dict[int, list[dict]] = {}
            for e in ev.validation_errors:
                seg = e.get("segment")
                if seg is not None:
                    by_segment.setdefault(int(seg), []).append(e)
            for i, errors in sorted(by_segment.items()):
                hot = None
                for e in errors:
                    if e.get("kind") in ("collision", "boundary") and e.get("pose") is not None:
                        obstacle = e.get("obstacle") if e.get("kind") == "collision" else None
                        edge = e.get("obstacle") if e.get("kind") == "boundary" else None
                        hot = self._hotspot(_local_pose(self.scene, e["pose"]), obstacle, edge,
                                            float(e.get("amount") or 0.0), f"attempt {k + 1}, segment {i}",
                                            self._guess(i, gears, anchors))
                        break
                status = "collision" if hot is not None else "validation_" + errors[0].get("kind", "error")
                self._segment_failed(rev, k, i, gears, anchors, hot, status, {})

    def _guess(self, i: int, gears, anchors) -> np.ndarray | None:
        """Poses of the failed segment's own initial guess (from its nominal start anchor)."""
        if not 0 <= i < len(gears):
            return None
        a = self.scene.start.as_array() if i == 0 else anchors[i - 1]
        return self.connector.path(a, anchors[i], gears[i], self.o.radius_factors[0])

    def _hotspot(self, pose: np.ndarray, obstacle, edge, amount: float, source: str,
                 guess: np.ndarray | None = None) -> HotSpot | None:
        """The hot spot of a collision at ``pose``: footprints keep ``edge_margin`` -- or as much as
        the failed segment's guess kept there, if more (the OCP strayed from it) -- plus the
        shortfall ``amount`` and ``hotspot_extra`` from the hit point (at most ``hotspot_max``)."""
        o = self.o
        point = hit_point(self.scene, pose, obstacle, edge)
        if point is None:
            return None
        kept = o.edge_margin
        if guess is not None and len(guess):
            kept = max(kept, float(np.min(point_rect_distance(self.scene.vehicle, guess, point))))
        distance = min(o.hotspot_max, kept + max(amount, 0.0) + o.hotspot_extra)
        return HotSpot((float(point[0]), float(point[1])), float(distance), obstacle, o.hotspot_reach, source)

    def _segment_failed(self, rev: Revision, k: int, i: int, gears, anchors, hot: HotSpot | None,
                        status: str, worst: dict) -> None:
        o = self.o
        pen = rev.penalties
        n = len(gears)
        if not 0 <= i < n:
            return
        prev = self.scene.start.as_array() if i == 0 else anchors[i - 1]
        end = anchors[i]
        mode = "forward" if gears[i] > 0 else "reverse"
        what = f"attempt {k + 1}, segment {i} ({mode})"
        # the failed connection's anchors: penalised exactly, offered shifted
        for j in (i - 1, i):
            if 0 <= j < n - 1:
                pen.node_penalty.append((anchors[j], EXACT_POSITION, EXACT_HEADING, FAILED_ANCHOR_COST))
        if hot is not None:
            pen.hotspots = pen.hotspots + (hot,)
            label = f"obstacle {hot.obstacle}" if hot.obstacle is not None else "the workspace boundary"
            rev.notes.append(f"{what} collided with {label} near ({hot.point[0] + self.scene.origin[0]:.2f}, "
                             f"{hot.point[1] + self.scene.origin[1]:.2f}): later footprints keep "
                             f"{hot.distance:.2f} m from that point")
            for j in (i - 1, i):
                if 0 <= j < n - 1:
                    self._shift(rev, anchors[j], hot, f"{what} collided with {label}")
            collision_pose = worst.get("pose")
            if collision_pose is not None:
                th = float(collision_pose[2])
                if abs(wrap_angle(th - prev[2])) > SHARP_TURN and abs(wrap_angle(th - end[2])) > SHARP_TURN:
                    pen.banned_edges.append((prev, end, gears[i]))
                    rev.notes.append(f"{what} collided in the middle of a sharp heading change: a staging pose is "
                                     "added in between (its direct connection is not used again)")
        if hot is None or status in NO_PROGRESS:
            pen.banned_edges.append((prev, end, gears[i]))
            reason = {"terminal_region_missed": "missed its terminal region", "max_iter": "ran out of iterations",
                      "solver_failed": "did not converge"}.get(status, f"failed ({status or 'unknown'})")
            rev.notes.append(f"{what} {reason}: a staging pose is added in between (direct connection not used again)")
        if i == n - 1:
            pen.final_mode_cost[gears[i]] = pen.final_mode_cost.get(gears[i], 0.0) + o.mode_switch_cost
            pen.banned_edges.append((prev, end, gears[i]))
            other = "reverse" if gears[i] > 0 else "forward"
            rev.notes.append(f"{what} was the final entry: a new staging pose for it, and a {other} entry is "
                             f"preferred if it works ({o.mode_switch_cost:.0f} m penalty on {mode})")

    def _drifted(self, rev: Revision, k: int, i: int, gears, anchors, offset) -> None:
        """Segment ``i`` made no progress from where segment ``i - 1`` ended, off its anchor: the
        approach to that anchor is revised (its connection is not used again), not segment ``i``,
        which the plan meant to start at the anchor."""
        pen = rev.penalties
        prev = self.scene.start.as_array() if i == 1 else anchors[i - 2]
        pen.banned_edges.append((prev, anchors[i - 1], gears[i - 1]))
        mode = "forward" if gears[i - 1] > 0 else "reverse"
        rev.notes.append(f"attempt {k + 1}, segment {i} made no progress from where segment {i - 1} ended, "
                         f"{offset[0]:.2f} m and {math.degrees(offset[1]):.1f} deg off its anchor: segment {i - 1} "
                         f"({mode}) approaches that anchor another way (its connection is not used again)")

    def _shift(self, rev: Revision, anchor: np.ndarray, hot: HotSpot, reason: str) -> None:
        """Offer ``anchor`` moved away from the hot spot by the shortfall (+ extra), if free."""
        o = self.o
        away = anchor[:2] + self.scene.vehicle.center_offset * np.array([math.cos(anchor[2]), math.sin(anchor[2])])
        away = away - np.asarray(hot.point)
        norm = float(np.hypot(*away))
        if norm < 1e-9:
            return
        u = away / norm
        for step in o.shift_steps:
            dist = step * hot.distance
            pose = np.array([anchor[0] + dist * u[0], anchor[1] + dist * u[1], anchor[2]])
            if not self.free.free(pose[None], o.anchor_margin, (hot,))[0]:
                continue
            clear = float(self.free.clearance(pose[None])[0])
            center = pose[:2] + self.scene.vehicle.center_offset * np.array([math.cos(pose[2]), math.sin(pose[2])])
            note = f"moved {dist:.2f} m away from the collision point ({reason})"
            rev.extra.append(Candidate(tuple(float(v) for v in pose), "shifted", clear,
                                       float(self.free.openness(center)), 0, 0, note))


def _gear_text(gears) -> str:
    return "-".join("F" if g > 0 else "R" for g in gears)
