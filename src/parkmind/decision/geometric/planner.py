"""Search over staging poses and mode sequences, and the ranking of candidate plans.

The plan space: sequences ``start -> p_1 -> ... -> p_{N-1} -> goal`` of at most ``max_segments``
single-gear segments, where every ``p_i`` is a staging-pose candidate (:mod:`.candidates`) and
every segment passes the single-gear reachability test of :mod:`.reach` in its gear. This is a
sparse search over *where the gear changes and stops are*; the motion in between is left to the
segment OCP (there is no dense path here to sample anchors from).

Cost of a plan, in metres of driving (``GeometricOptions``):

* the length of every segment's Dubins guess;
* ``segment_cost`` per segment and ``gear_change_cost`` per gear change;
* per intermediate anchor, ``anchor_clearance_cost x (1 - clearance / anchor_clearance_good)``
  when its footprint clearance is below ``anchor_clearance_good`` (staging belongs in open
  space; a roomy anchor also gets a wide terminal region in Algorithm 1);
* per segment, ``edge_clearance_cost x (1 - c / edge_clearance_good)`` when its guess passes
  closer than ``edge_clearance_good``;
* for the final segment, ``goal_turn_cost`` per radian of heading change times the confinement
  of the goal (``1 - clearance / anchor_clearance_good``): major heading changes belong in open
  areas, the confined goal region is for the final entry;
* the penalties of a :class:`Penalties` object (revision after feedback, knowledge preferences);
* relaxed search only: ``relaxed_overlap_cost`` per metre of colliding guess.

Search: lazy weighted A* (Cohen et al.'s lazy edge evaluation with partial expansion): the
states are (candidate, gear of the last segment, segments so far, gear changes so far); each
expanded state yields its successors one at a time in order of a lower bound (straight-line
distance), a successor's Dubins length is computed when it reaches the top of the queue, and its
collision test only after that. The heuristic is the Reeds-Shepp distance to the goal (a lower
bound of any multi-gear path) plus one segment. It is deterministic: ties break on insertion order.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from dataclasses import dataclass, field

import numpy as np
import ompl.base as ob

from parkmind.decision.geometric.candidates import Candidate
from parkmind.decision.geometric.heuristic import GoalDistance
from parkmind.decision.geometric.options import GeometricOptions
from parkmind.decision.geometric.reach import OMPL_BOUND, Connector, HotSpot, Reach
from parkmind.scene.pose import wrap_angle

START, GOAL = 0, 1  # node indices of the start and the goal in every graph


@dataclass(frozen=True)
class Constraints:
    """Hard rules on the mode sequence (from knowledge tags); ``None`` = free."""

    final_modes: frozenset[int] = frozenset({1, -1})
    first_modes: frozenset[int] = frozenset({1, -1})
    max_segments: int | None = None
    max_gear_changes: int | None = None
    stage: str | None = None  # "far_side", "near_side", "open_side": where the last staging pose lies
    stage_forbidden: frozenset[str] = frozenset()


@dataclass
class Penalties:
    """Soft and hard revisions of the ranking (from feedback and from earlier attempts)."""

    hotspots: tuple[HotSpot, ...] = ()
    node_penalty: list[tuple[np.ndarray, float, float, float]] = field(default_factory=list)  # pose, dpos, dth, cost
    banned_edges: list[tuple[np.ndarray, np.ndarray, int]] = field(default_factory=list)  # from, to, gear
    final_mode_cost: dict[int, float] = field(default_factory=dict)  # gear -> extra cost of the final segment
    banned_plans: list[tuple[tuple[int, ...], np.ndarray]] = field(default_factory=list)  # gears, anchors (N-1, 3)
    similar_position: float = 0.6  # [m]
    similar_heading: float = math.radians(12.0)  # [rad]


@dataclass(frozen=True)
class PlanStep:
    """One segment of a candidate plan: drive to node ``node`` in ``direction``."""

    node: int
    direction: int
    reach: Reach
    cost: float  # [m] this segment's share of the plan cost


@dataclass(frozen=True)
class CandidatePlan:
    """A ranked candidate plan over the graph's nodes."""

    steps: tuple[PlanStep, ...]
    cost: float  # [m]
    relaxed: bool  # found by the relaxed search (some guess collides)
    expansions: int

    @property
    def gears(self) -> tuple[int, ...]:
        return tuple(s.direction for s in self.steps)

    @property
    def gear_changes(self) -> int:
        return sum(1 for a, b in zip(self.gears, self.gears[1:]) if a != b)


class Graph:
    """Nodes of one search: start (0), goal (1), then the staging-pose candidates."""

    def __init__(self, start: Candidate, goal: Candidate, candidates: list[Candidate], r_min: float,
                 ground: GoalDistance | None = None):
        self.nodes: list[Candidate] = [start, goal, *candidates]
        self.poses = np.array([c.pose for c in self.nodes], dtype=float)
        self.clearance = np.array([c.clearance for c in self.nodes], dtype=float)
        self.r_min = r_min
        self.ground_model = ground
        self.ground = np.zeros(len(self.nodes)) if ground is None else ground.distance(self.poses[:, :2])
        self.ground[GOAL] = 0.0
        self.keys = [tuple(round(float(v), 6) for v in p) for p in self.poses]
        rs = ob.ReedsSheppStateSpace(r_min)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(-OMPL_BOUND)
        bounds.setHigh(OMPL_BOUND)
        rs.setBounds(bounds)
        a, b = rs.allocState(), rs.allocState()
        g = self.poses[GOAL]
        b.setX(g[0]), b.setY(g[1]), b.setYaw(g[2])
        h = np.empty(len(self.nodes))
        for i, p in enumerate(self.poses):
            a.setX(p[0]), a.setY(p[1]), a.setYaw(p[2])
            h[i] = rs.distance(a, b)
        # [m] lower bound of the path length to the goal: Reeds-Shepp (kinematics, no obstacles)
        # or the free-space distance of the reference point (obstacles, no kinematics)
        self.to_goal = np.maximum(h, self.ground)

    def __len__(self) -> int:
        return len(self.nodes)

    def with_nodes(self, extra: list[Candidate]) -> "Graph":
        """A new graph with ``extra`` candidates appended (node numbers of this one stay valid)."""
        return Graph(self.nodes[START], self.nodes[GOAL], self.nodes[2:] + list(extra), self.r_min, self.ground_model)


class EdgeCache:
    """Reachability results keyed by the two poses (:attr:`Graph.keys`), the gear, the margin and
    the hot spots: independent of node numbering, so revisions may add nodes without
    invalidating it, and shared by every search on the scene."""

    def __init__(self, connector: Connector):
        self.connector = connector
        self._reach: dict[tuple, Reach] = {}
        self._length: dict[tuple, float] = {}
        self._robust: dict[tuple, bool] = {}

    def length(self, ka: tuple, kb: tuple, a, b, d: int) -> float:
        key = (ka, kb, d)
        if key not in self._length:
            self._length[key] = self.connector.length(b, a) if d < 0 else self.connector.length(a, b)
        return self._length[key]

    def reach(self, ka: tuple, kb: tuple, a, b, d: int, margin: float, hotspots: tuple[HotSpot, ...],
              max_length: float, end_clearance: tuple[float, float], need_overlap: bool) -> Reach:
        key = (ka, kb, d, round(margin, 6), hotspots, need_overlap)
        if key not in self._reach:
            self._reach[key] = self.connector.reach(a, b, d, margin, hotspots, max_length, end_clearance, need_overlap)
        return self._reach[key]

    def robust(self, ka: tuple, kb: tuple, a, b, d: int, r: Reach, arrival: int, turn_sign: float,
               radius: float, heading_tol: float) -> bool:
        """Whether the guess a -> b keeps about its length when the previous segment (driven in
        gear ``arrival``, turning with sign ``turn_sign``) stops short of ``a`` inside its
        terminal region: ``radius`` [m] before it along its path, or ``heading_tol`` [rad] less
        turned, or both (where the segment OCP tends to stop: the terminal penalty is traded
        against path length and steering). Dubins paths jump to a loop when the start passes the
        point where the turn must begin; the OCP cannot repair a loop in a confined space."""
        key = (ka, kb, d, r.factor, arrival, turn_sign, round(radius, 3), round(heading_tol, 3))
        if key not in self._robust:
            c = self.connector
            slack = ROBUST_LOOP_FRACTION * 2.0 * math.pi * c.free.vehicle.min_turning_radius * r.factor
            ok = True
            back = (-arrival * radius * math.cos(a[2]), -arrival * radius * math.sin(a[2]))
            dth = -turn_sign * heading_tol
            for p in ((a[0], a[1], a[2] + dth), (a[0] + back[0], a[1] + back[1], a[2]),
                      (a[0] + back[0], a[1] + back[1], a[2] + dth)):
                length = c.length(b, p, r.factor) if d < 0 else c.length(p, b, r.factor)
                if length > r.length + slack:
                    ok = False
                    break
            self._robust[key] = ok
        return self._robust[key]

    def __len__(self) -> int:
        return len(self._reach)


ROBUST_LOOP_FRACTION = 0.3  # [-] a perturbed guess longer by this fraction of a full circle counts as a loop


def _similar(poses: np.ndarray, pose: np.ndarray, dpos: float, dth: float) -> np.ndarray:
    return (np.hypot(poses[:, 0] - pose[0], poses[:, 1] - pose[1]) < dpos) & (np.abs(wrap_angle(poses[:, 2] - pose[2])) < dth)


@dataclass(frozen=True)
class SearchStats:
    expansions: int
    edges_evaluated: int
    time: float  # [s]
    status: str  # "found", "exhausted", "budget"


class Planner:
    """Lazy A* over one graph (see the module docstring)."""

    def __init__(self, graph: Graph, cache: EdgeCache, options: GeometricOptions, constraints: Constraints,
                 penalties: Penalties, side_axis: np.ndarray | None = None):
        self.g = graph
        self.cache = cache
        self.o = options
        self.c = constraints
        self.p = penalties
        n = len(graph)
        o = options
        # per-node cost of using it as an intermediate anchor
        clear = graph.clearance
        self.node_cost = o.anchor_clearance_cost * np.clip(1.0 - clear / o.anchor_clearance_good, 0.0, 1.0)
        for pose, dpos, dth, cost in penalties.node_penalty:
            self.node_cost = self.node_cost + cost * _similar(graph.poses, pose, dpos, dth)
        self.usable = np.ones(n, dtype=bool)
        self.usable[START] = False
        for h in penalties.hotspots:  # anchors themselves must respect the hot spots
            from parkmind.decision.geometric.reach import point_rect_distance

            veh = cache.connector.free.vehicle
            d = point_rect_distance(veh, graph.poses, h.point)
            near = np.hypot(graph.poses[:, 0] - h.point[0], graph.poses[:, 1] - h.point[1]) <= h.reach + veh.circumradius
            self.usable &= ~(near & (d < h.distance))
        self.usable[GOAL] = True
        # staging side (knowledge): side of the last staging pose relative to the goal, along side_axis
        self.side = None
        if side_axis is not None:
            rel = graph.poses[:, :2] - graph.poses[GOAL, :2]
            self.side = rel @ side_axis  # > 0: beyond the goal as seen from the start
        goal_clear = float(clear[GOAL])
        self.goal_confinement = float(np.clip(1.0 - goal_clear / o.anchor_clearance_good, 0.0, 1.0))
        self.max_segments = min(o.max_segments, constraints.max_segments or o.max_segments)

    # -- costs -----------------------------------------------------------------------------------
    def _banned_edge(self, u: int, v: int, d: int) -> bool:
        pu, pv = self.g.poses[u], self.g.poses[v]
        dp, dh = self.p.similar_position, self.p.similar_heading
        for a, b, gear in self.p.banned_edges:
            if gear == d and _similar(pu[None], a, dp, dh)[0] and _similar(pv[None], b, dp, dh)[0]:
                return True
        return False

    def _stage_ok(self, u: int) -> bool:
        """Knowledge rule on the last staging pose (the start of the final segment)."""
        if self.side is None or u == START:
            return True
        far = self.side[u] > 0.0
        openest = self.g.clearance[u] >= 0.5 * self.o.anchor_clearance_good
        label = {"far_side": far, "near_side": not far, "open_side": openest}
        if self.c.stage is not None and not label.get(self.c.stage, True):
            return False
        return not any(label.get(s, False) for s in self.c.stage_forbidden)

    def edge_cost(self, u: int, v: int, d: int, prev_gear: int, r: Reach, relaxed: bool) -> float:
        o = self.o
        cost = r.length + o.segment_cost
        if prev_gear != 0 and prev_gear != d:
            cost += o.gear_change_cost
        if r.feasible:
            cost += o.edge_clearance_cost * float(np.clip(1.0 - r.clearance / o.edge_clearance_good, 0.0, 1.0))
        elif relaxed:
            cost += o.relaxed_overlap_cost * r.colliding + o.edge_clearance_cost
        if v == GOAL:
            cost += o.goal_turn_cost * self.goal_confinement * r.turn + self.p.final_mode_cost.get(d, 0.0)
        else:
            cost += float(self.node_cost[v])
        return cost

    def _lower(self, u: int, v: int, d: int, prev_gear: int, length: float) -> float:
        o = self.o
        cost = length + o.segment_cost + (o.gear_change_cost if prev_gear not in (0, d) else 0.0)
        if v == GOAL:
            cost += self.p.final_mode_cost.get(d, 0.0)
        else:
            cost += float(self.node_cost[v])
        return cost

    def _h(self, v: int) -> float:
        return 0.0 if v == GOAL else float(self.g.to_goal[v]) + self.o.segment_cost

    # -- search ----------------------------------------------------------------------------------
    def search(self, relaxed: bool = False, deadline: float | None = None) -> tuple[CandidatePlan | None, SearchStats]:
        """The cheapest plan under the constraints and penalties, or ``None``."""
        o = self.o
        t0 = time.perf_counter()
        margin = o.relaxed_margin if relaxed else o.edge_margin
        poses = self.g.poses
        keys = self.g.keys
        n = len(self.g)
        w = o.heuristic_weight
        counter = itertools.count()
        heap: list = []
        # state: (node, gear, segments, gear changes); parents for backtracking
        states: list[tuple[int, int, int, int]] = [(START, 0, 0, 0)]
        g_cost: list[float] = [0.0]
        parent: list[int] = [-1]
        via: list[Reach | None] = [None]
        closed: dict[tuple[int, int], list[tuple[int, int, float]]] = {}
        evaluated = 0
        expansions = 0

        ground = self.g.ground
        node_extra = np.where(np.arange(n) == GOAL, 0.0, self.node_cost)
        h_all = np.array([self._h(v) for v in range(n)])

        def successors(sid: int):
            node, gear, k, changes = states[sid]
            if k >= self.max_segments:
                return None
            dist = np.hypot(poses[:, 0] - poses[node, 0], poses[:, 1] - poses[node, 1])
            mask = self.usable & (dist <= o.max_edge_length)
            dist = np.maximum(dist, np.abs(ground - ground[node]))  # both are lower bounds of the edge length
            mask[node] = False
            if k + 1 == self.max_segments:
                mask &= np.arange(n) == GOAL
            cand = np.flatnonzero(mask)
            keys, vs, ds = [], [], []
            for d in (1, -1):
                if k == 0 and d not in self.c.first_modes:
                    continue
                ch = changes + (1 if gear not in (0, d) else 0)
                if self.c.max_gear_changes is not None and ch > self.c.max_gear_changes:
                    continue
                cd = cand
                if d not in self.c.final_modes or not self._stage_ok(node):
                    cd = cd[cd != GOAL]
                lb = (g_cost[sid] + dist[cd] + o.segment_cost + (o.gear_change_cost if gear not in (0, d) else 0.0)
                      + node_extra[cd] + w * h_all[cd])
                if GOAL in cd:
                    lb = lb + np.where(cd == GOAL, self.p.final_mode_cost.get(d, 0.0), 0.0)
                keys.append(lb)
                vs.append(cd)
                ds.append(np.full(len(cd), d))
            if not keys:
                return None
            keys, vs, ds = np.concatenate(keys), np.concatenate(vs), np.concatenate(ds)
            order = np.lexsort((ds, vs, keys))
            return list(zip(keys[order].tolist(), vs[order].tolist(), ds[order].tolist()))

        def push_generator(sid: int):
            succ = successors(sid)
            if succ:
                heapq.heappush(heap, (succ[0][0], next(counter), "gen", sid, succ, 0))

        push_generator(0)
        best: CandidatePlan | None = None
        status = "exhausted"
        while heap:
            if (expansions >= o.max_expansions or evaluated >= o.max_evaluations
                    or (deadline is not None and time.perf_counter() > deadline)):
                status = "budget"
                break
            f, _, kind, *rest = heapq.heappop(heap)
            if kind == "gen":
                sid, succ, i = rest
                _, v, d = succ[i]
                heapq.heappush(heap, (f, next(counter), "lb", sid, v, d))
                if i + 1 < len(succ):
                    heapq.heappush(heap, (succ[i + 1][0], next(counter), "gen", sid, succ, i + 1))
                continue
            if kind == "lb":  # straight-line bound -> Dubins length bound
                sid, v, d = rest
                u, gear = states[sid][0], states[sid][1]
                if self.p.banned_edges and self._banned_edge(u, v, d):
                    continue
                length = self.cache.length(keys[u], keys[v], poses[u], poses[v], d)
                if length > o.max_edge_length:
                    continue
                fl = g_cost[sid] + self._lower(u, v, d, gear, length) + w * self._h(v)
                heapq.heappush(heap, (fl, next(counter), "len", sid, v, d))
                continue
            if kind == "len":  # Dubins length bound -> collision test and true cost
                sid, v, d = rest
                u, gear = states[sid][0], states[sid][1]
                r = self.cache.reach(keys[u], keys[v], poses[u], poses[v], d, margin, self.p.hotspots,
                                     o.max_edge_length, (float(self.g.clearance[u]), float(self.g.clearance[v])), relaxed)
                evaluated += 1
                if not r.feasible and not (relaxed and math.isfinite(r.colliding)):
                    continue
                fragile = False
                if u != START and r.feasible:
                    radius = max(o.terminal_r_min, min(o.terminal_eps, o.terminal_k * float(self.g.clearance[u])))
                    pu = states[parent[sid]][0]
                    turn = float(wrap_angle(poses[u, 2] - poses[pu, 2]))
                    sign = 0.0 if abs(turn) < 1e-6 else math.copysign(1.0, turn)
                    fragile = not self.cache.robust(keys[u], keys[v], poses[u], poses[v], d, r, gear, sign,
                                                    radius, o.terminal_heading_tol)
                    if fragile and not relaxed:
                        continue
                gc = g_cost[sid] + self.edge_cost(u, v, d, gear, r, relaxed) + (o.fragile_cost if fragile else 0.0)
                heapq.heappush(heap, (gc + w * self._h(v), next(counter), "done", sid, v, d, r, gc))
                continue
            # "done": a new state
            sid, v, d, r, gc = rest
            _, gear, k, changes = states[sid]
            key = (v, d)
            nk, nch = k + 1, changes + (1 if gear not in (0, d) else 0)
            if any(k2 <= nk and c2 <= nch and cost2 <= gc + 1e-9 for k2, c2, cost2 in closed.get(key, [])):
                continue
            states.append((v, d, nk, nch))
            g_cost.append(gc)
            parent.append(sid)
            via.append(r)
            new = len(states) - 1
            expansions += 1
            if v == GOAL:
                plan = self._backtrack(new, states, parent, via, g_cost, relaxed, expansions)
                if self._plan_banned(plan):
                    continue  # not closed: a different plan may still reach the goal this way
                best = plan
                status = "found"
                break
            closed.setdefault(key, []).append((nk, nch, gc))
            push_generator(new)
        stats = SearchStats(expansions, evaluated, time.perf_counter() - t0, status)
        return best, stats

    def _backtrack(self, sid, states, parent, via, g_cost, relaxed, expansions) -> CandidatePlan:
        steps = []
        while parent[sid] >= 0:
            node, d, _, _ = states[sid]
            steps.append(PlanStep(node, d, via[sid], g_cost[sid] - g_cost[parent[sid]]))
            sid = parent[sid]
        steps.reverse()
        return CandidatePlan(tuple(steps), float(sum(s.cost for s in steps)), relaxed, expansions)

    def _plan_banned(self, plan: CandidatePlan) -> bool:
        """Whether ``plan`` repeats a banned plan: same gears and every intermediate anchor similar."""
        anchors = self.g.poses[[s.node for s in plan.steps[:-1]]]
        for gears, banned in self.p.banned_plans:
            if gears != plan.gears:
                continue
            if len(banned) == 0 or all(_similar(anchors[i:i + 1], banned[i], self.p.similar_position,
                                                 self.p.similar_heading)[0] for i in range(len(banned))):
                return True
        return False
