"""The geometric decider for vehicles that turn in place (the differential-drive robot).

No Dubins paths (``R_min = 0``): a robot moves between *turning spots* by straight translations
and reorients by rotating in place, so reachability is straight-line-plus-rotation:

* a **turning spot** is a position where the robot can rotate through every heading: the disc
  of radius ``circumradius + margin`` around it is inside W and clear of O. Spots are sampled on
  a grid (``spacing``) plus the points along the start's and the goal's heading lines (the robot
  may start or end where it cannot turn, e.g. in a dead-end aisle);
* a **move** from ``a`` to ``b`` in mode forward (heading along ``b - a``) or reverse (heading
  along ``a - b``) is feasible when the footprint swept by the translation -- a rectangle from
  ``a``'s rear (front, in reverse) to ``b``'s front (rear), inflated by ``margin`` -- is inside W
  and clear of O; a rotation is feasible at a turning spot only, except that start and goal keep
  their own headings (a move out of the start runs along the start heading unless the start is a
  spot, a move into the goal along the goal heading unless the goal is a spot);
* Dijkstra over (position, gear, heading) states with cost ``length (x reverse_factor in
  reverse) + segment_cost + turn_cost x rotation`` per move and ``gear_cost`` per gear change
  gives the plan; consecutive moves in one gear through a spot
  where the heading changes by less than ``merge_angle`` are merged into one segment.

Each move becomes one plan segment (anchor: its end position with the move heading; the last:
the goal): the segment OCP rotates in place at the segment's start and end (``DiffDrive``). A
later attempt widens ``margin`` (feedback), so a plan that failed close to a wall moves away.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene.pose import Pose, wrap_angle
from parkmind.scene.scene import Scene


@dataclass(frozen=True)
class InPlaceOptions:
    spacing: float = 0.3  # [m] grid of candidate turning spots
    margin: float = 0.10  # [m] clearance kept by moves and turning spots (d_safe 0.05 + slack)
    margin_step: float = 0.05  # [m] added per failed attempt
    max_move: float = 6.0  # [m] longest single move considered
    segment_cost: float = 1.0  # [m] per segment (fewer stops, fewer rotations)
    gear_cost: float = 2.0  # [m] per gear change
    reverse_factor: float = 1.5  # [-] reverse metres cost this much more (robots look and drive forward)
    turn_cost: float = 0.3  # [m/rad] rotation at a spot (approximate, from the incoming move heading)
    merge_angle: float = math.radians(3.0)  # [rad]
    line_step: float = 0.2  # [m] spacing of the start / goal heading-line points


@dataclass(frozen=True)
class Move:
    a: int
    b: int
    direction: int  # +1 forward, -1 reverse
    heading: float  # [rad] of the robot during the move
    length: float  # [m]


class InPlacePlanner:
    """Turning spots, straight moves, Dijkstra (see the module docstring)."""

    def __init__(self, scene: Scene, options: InPlaceOptions = InPlaceOptions()):
        self.scene, self.options = scene, options
        veh = scene.vehicle
        self.rear, self.front, self.half = veh.rear_overhang, veh.length - veh.rear_overhang, 0.5 * veh.width
        self.radius = veh.circumradius
        self.obstacles = scene.obstacle_union if scene.obstacles else None
        self.workspace = scene.workspace
        shapely.prepare(self.workspace)
        if self.obstacles is not None:
            shapely.prepare(self.obstacles)

    # -- geometry ---------------------------------------------------------------------------------
    def _clear(self, geoms: np.ndarray, margin: float) -> np.ndarray:
        inside = shapely.contains(self.workspace, shapely.buffer(geoms, margin)) if margin > 0 else shapely.contains(self.workspace, geoms)
        if self.obstacles is None:
            return inside
        return inside & ~shapely.dwithin(geoms, self.obstacles, margin)

    def turning_spots(self, points: np.ndarray, margin: float) -> np.ndarray:
        discs = shapely.buffer(shapely.points(points), self.radius, quad_segs=8)
        return self._clear(discs, margin)

    def sweep_polygon(self, a, b, direction: int, heading: float) -> Polygon:
        c, s = math.cos(heading), math.sin(heading)
        ahead, behind = (self.front, self.rear)
        along = np.array([c, s])
        across = np.array([-s, c]) * self.half
        length = float(np.dot(np.asarray(b) - np.asarray(a), along))  # signed: negative in reverse
        lo, hi = min(0.0, length) - behind, max(0.0, length) + ahead
        p = np.asarray(a, dtype=float)
        corners = [p + lo * along - across, p + hi * along - across, p + hi * along + across, p + lo * along + across]
        return Polygon(corners)

    # -- the graph --------------------------------------------------------------------------------
    def _line_points(self, pose: Pose, sign: float, margin: float) -> list[np.ndarray]:
        """Points along ``pose``'s heading line (``sign`` +1 ahead, -1 behind) reachable from it
        by a straight move (clear sweep), nearest first."""
        out = []
        d = np.array([math.cos(pose.theta), math.sin(pose.theta)]) * sign
        origin = np.array([pose.x, pose.y])
        k = 1
        while k * self.options.line_step <= self.options.max_move:
            q = origin + d * k * self.options.line_step
            poly = self.sweep_polygon(origin, q, 1, pose.theta)
            if not self._clear(np.array([poly], dtype=object), margin)[0]:
                break
            out.append(q)
            k += 1
        return out

    def plan(self, margin: float | None = None) -> tuple[ManeuverPlan | None, list[str]]:
        o, scene = self.options, self.scene
        margin = o.margin if margin is None else margin
        start, goal = scene.start, scene.goal
        minx, miny, maxx, maxy = self.workspace.bounds
        gx, gy = np.meshgrid(np.arange(minx + o.spacing / 2, maxx, o.spacing), np.arange(miny + o.spacing / 2, maxy, o.spacing))
        grid = np.column_stack([gx.ravel(), gy.ravel()])
        lines = self._line_points(start, 1.0, margin) + self._line_points(start, -1.0, margin)
        lines += self._line_points(goal, 1.0, margin) + self._line_points(goal, -1.0, margin)
        pts = np.vstack([[start.x, start.y], [goal.x, goal.y]] + ([np.array(lines)] if lines else []) + [grid])
        spot = self.turning_spots(pts, margin)
        keep = np.concatenate([[True, True], spot[2:]])  # start and goal always; others only as turning spots
        pts, spot = pts[keep], spot[keep]
        notes = [f"robot reachability: {int(spot[2:].sum())} turning spots (margin {margin:.2f} m, grid {o.spacing:.2f} m); "
                 f"start {'can' if spot[0] else 'cannot'} turn in place, goal {'can' if spot[1] else 'cannot'}"]
        moves = self._moves(pts, spot, margin)
        path = self._dijkstra(pts, spot, moves)
        if path is None:
            return None, notes + ["no sequence of straight moves and in-place rotations connects start and goal"]
        return self._to_plan(pts, path), notes + [f"{len(path)} move(s), {len(moves)} feasible moves in the graph"]

    def _moves(self, pts: np.ndarray, spot: np.ndarray, margin: float) -> dict[int, list[Move]]:
        o, start, goal = self.options, self.scene.start, self.scene.goal
        n = len(pts)
        cand, polys = [], []
        tree = shapely.STRtree(shapely.points(pts))
        for a in range(n):
            if a == 1:
                continue  # nothing leaves the goal
            near = tree.query(shapely.Point(pts[a]).buffer(o.max_move))
            for b in near:
                if b == a or b == 0:
                    continue
                delta = pts[b] - pts[a]
                dist = float(np.hypot(*delta))
                if dist < 1e-6 or dist > o.max_move:
                    continue
                along = math.atan2(delta[1], delta[0])
                for direction in (1, -1):
                    heading = along if direction > 0 else along + math.pi
                    if a == 0 and not spot[0] and abs(wrap_angle(heading - start.theta)) > 1e-6:
                        continue
                    if b == 1 and not spot[1] and abs(wrap_angle(heading - goal.theta)) > 1e-6:
                        continue
                    cand.append(Move(a, b, direction, float(wrap_angle(heading)), dist))
                    polys.append(self.sweep_polygon(pts[a], pts[b], direction, heading))
        ok = self._clear(np.array(polys, dtype=object), margin) if polys else np.zeros(0, dtype=bool)
        out: dict[int, list[Move]] = {}
        for mv, good in zip(cand, ok):
            if good:
                out.setdefault(mv.a, []).append(mv)
        return out

    def _dijkstra(self, pts, spot, moves) -> list[Move] | None:
        o = self.options
        start = self.scene.start
        # state: (node, gear, heading bucket) -- the bucket prices the rotation at the next spot
        buckets = 16

        def bucket(h: float) -> int:
            return int(round((h % (2 * math.pi)) / (2 * math.pi / buckets))) % buckets

        def angle(bk: int) -> float:
            return bk * 2 * math.pi / buckets

        s0 = (0, 0, bucket(start.theta))
        dist = {s0: 0.0}
        parent: dict = {}
        heap = [(0.0, 0, s0)]
        count = 0
        while heap:
            cost, _, state = heapq.heappop(heap)
            if cost > dist.get(state, math.inf):
                continue
            node, gear, hb = state
            if node == 1:
                path = []
                while state in parent:
                    state, mv = parent[state]
                    path.append(mv)
                return path[::-1]
            h_in = start.theta if node == 0 else angle(hb)
            for mv in moves.get(node, ()):
                turn = abs(wrap_angle(mv.heading - h_in))
                length = mv.length * (o.reverse_factor if mv.direction < 0 else 1.0)
                c = cost + length + o.segment_cost + o.turn_cost * turn + (o.gear_cost if gear and gear != mv.direction else 0.0)
                nxt = (mv.b, mv.direction, bucket(mv.heading))
                if c < dist.get(nxt, math.inf) - 1e-12:
                    dist[nxt] = c
                    parent[nxt] = (state, mv)
                    count += 1
                    heapq.heappush(heap, (c, count, nxt))
        return None

    def _to_plan(self, pts, path: list[Move]) -> ManeuverPlan:
        o, goal = self.options, self.scene.goal
        merged: list[list[Move]] = []
        for mv in path:
            if merged and merged[-1][-1].direction == mv.direction and abs(wrap_angle(mv.heading - merged[-1][-1].heading)) < o.merge_angle:
                merged[-1].append(mv)
            else:
                merged.append([mv])
        segs = []
        for i, group in enumerate(merged):
            last = group[-1]
            mode = "forward" if last.direction > 0 else "reverse"
            length = sum(m.length for m in group)
            if i == len(merged) - 1:
                anchor = goal
                end = "the goal" + ("" if abs(wrap_angle(goal.theta - last.heading)) < 1e-6 else
                                    f", rotating in place {math.degrees(abs(wrap_angle(goal.theta - last.heading))):.0f} deg there")
            else:
                anchor = Pose(float(pts[last.b][0]), float(pts[last.b][1]), last.heading)
                nxt = merged[i + 1][0]
                end = (f"a turning spot ({anchor.x:.2f}, {anchor.y:.2f}), where it rotates in place "
                       f"{math.degrees(abs(wrap_angle(nxt.heading - last.heading))):.0f} deg for the next move")
            first = group[0]
            segs.append(PlanSegment(anchor=anchor, mode=mode, rationale=(
                f"{mode} {length:.2f} m in a straight line at heading {math.degrees(first.heading):.0f} deg "
                f"(after rotating in place where needed) to {end}; the swept footprint keeps the margin")))
        return ManeuverPlan(segments=tuple(segs))
