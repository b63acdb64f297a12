"""Search over staging poses and mode sequences, and the ranking of candidate plans.

The plan space: sequences ``start -> p_1 -> ... -> p_{N-1} -> goal`` of at most ``max_segments``
single-gear segments, every ``p_i`` a staging-pose candidate (:mod:`.candidates`,
:mod:`.bridges`). This is a sparse search over *where the stops and gear changes are*; the
motion in between is left to the segment OCP (there is no dense path to sample anchors from).

Cost of a plan, in metres of driving (``GeometricOptions``):

* the length of every segment's Dubins guess (the OCP's initial guess);
* ``segment_cost`` per segment and ``gear_change_cost`` per gear change;
* per intermediate anchor, ``anchor_clearance_cost x (1 - clearance / anchor_clearance_good)``
  when its footprint clearance is below ``anchor_clearance_good`` (staging belongs in open
  space, where Algorithm 1 also grants a wide terminal region);
* per segment, ``edge_clearance_cost x (1 - c / edge_clearance_good)`` when its guess passes
  closer than ``edge_clearance_good``; a guess that misses ``edge_margin`` costs
  ``overlap_cost`` per metre of overlapping path plus ``edge_clearance_cost`` and
  ``tight_cost`` (it stays
  possible: the OCP can push a slightly colliding guess clear, but clean plans win);
* ``fragile_cost`` (four times for the worst case) when a segment's guess turns into a loop if the
  previous segment stops slightly short of its anchor (see :meth:`EdgeCache.robust`);
* for the final segment, ``goal_turn_cost`` per radian of heading change times the confinement
  of the goal: major heading changes belong in open areas, the confined goal region is for the
  final entry;
* the revisions of :class:`Penalties` (failed attempts) and the rules of :class:`Constraints`.

Search: weighted A* (``heuristic_weight``) with partial expansion and lazy edge evaluation
(LazySP, Dellin & Srinivasa 2016): states are (candidate, gear of the last segment, segments,
gear changes); an expanded state yields its successors one at a time, ordered by a bound from a
vectorised screen of all its connections (:meth:`Connector.screen`); a successor gets a cheap
estimate when it reaches the top of the queue; the exact test runs only on the connections of a
plan the A* returns, which is re-searched if one of them turns out worse. The heuristic is the
larger of the Reeds-Shepp distance and the free-space distance (:mod:`.heuristic`) plus one
segment. Deterministic: ties break on node index and insertion order.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from dataclasses import replace

import numpy as np

from parkmind.decision.geometric.graph import (
    GOAL,
    ROBUST_NEAR,
    START,
    CandidatePlan,
    Constraints,
    EdgeCache,
    Graph,
    Penalties,
    PlanStep,
    SearchStats,
    similar,
)
from parkmind.decision.geometric.heuristic import GoalDistance
from parkmind.decision.geometric.options import GeometricOptions
from parkmind.decision.geometric.reach import Reach, point_rect_distance
from parkmind.scene.pose import wrap_angle

GREEDY_WEIGHT = 6.0  # [-] heuristic weight of the fallback pass when the budget ends before any plan
GREEDY_BUDGET = 5000  # [-] connections that fallback pass may estimate

__all__ = ["GOAL", "START", "CandidatePlan", "Constraints", "EdgeCache", "Graph", "Penalties", "Planner",
           "PlanStep", "SearchStats"]


class Planner:
    """Lazy A* over one graph (see the module docstring), in either time direction.

    ``backward=True`` searches from the goal towards the start over time-reversed segments (a
    segment a -> b in gear d is the same path as b -> a in gear -d, read backwards). Parking
    goals are usually the confined end, where few connections exist, so growing the search from
    there tests far fewer connections; the costs, rules and tests are those of the real plan.
    """

    def __init__(self, graph: Graph, cache: EdgeCache, options: GeometricOptions, constraints: Constraints,
                 penalties: Penalties, side_axis: np.ndarray | None = None, backward: bool = False,
                 from_start: GoalDistance | None = None):
        self.g = graph
        self.cache = cache
        self.o = options
        self.c = constraints
        self.p = penalties
        self.backward = backward
        n = len(graph)
        o = options
        clear = graph.clearance
        # per-node cost of using it as an intermediate anchor
        self.node_cost = o.anchor_clearance_cost * np.clip(1.0 - clear / o.anchor_clearance_good, 0.0, 1.0)
        for pose, dpos, dth, cost in penalties.node_penalty:
            self.node_cost = self.node_cost + cost * similar(graph.poses, pose, dpos, dth)
        self.node_cost[START] = self.node_cost[GOAL] = 0.0
        self.usable = np.ones(n, dtype=bool)
        veh = cache.connector.free.vehicle
        for h in penalties.hotspots:  # anchors themselves must respect the hot spots
            d = point_rect_distance(veh, graph.poses, h.point)
            near = np.hypot(graph.poses[:, 0] - h.point[0], graph.poses[:, 1] - h.point[1]) <= h.reach + veh.circumradius
            self.usable &= ~(near & (d < h.distance))
        self.usable[START] = self.usable[GOAL] = True
        # staging side (knowledge): side of the last staging pose relative to the goal, along side_axis
        self.side = None
        if side_axis is not None:
            self.side = (graph.poses[:, :2] - graph.poses[GOAL, :2]) @ side_axis  # > 0: beyond the goal
        # staging boxes (knowledge): every node's reference point in the goal's frame
        goal = graph.poses[GOAL]
        rel = graph.poses[:, :2] - goal[:2]
        cos_g, sin_g = math.cos(goal[2]), math.sin(goal[2])
        self.goal_frame = np.stack([rel[:, 0] * cos_g + rel[:, 1] * sin_g, -rel[:, 0] * sin_g + rel[:, 1] * cos_g], axis=1)
        self.goal_confinement = float(np.clip(1.0 - clear[GOAL] / o.anchor_clearance_good, 0.0, 1.0))
        self.max_segments = min(o.max_segments, constraints.max_segments or o.max_segments)
        self.sequence = constraints.sequence  # an exact gear sequence (real order), or None
        if self.sequence is not None:
            self.max_segments = min(self.max_segments, len(self.sequence))
        # heuristic: lower bound of the remaining cost from a node to the search's destination
        if backward:
            rs = graph.rs_from(START)
            ground = from_start.distance(graph.poses[:, :2]) if from_start is not None else np.zeros(n)
            ground[START] = 0.0
            self.ground = ground
            self.h = np.maximum(rs, ground) + o.segment_cost
            self.h[START] = 0.0
        else:
            self.ground = graph.ground
            self.h = graph.to_goal + o.segment_cost
            self.h[GOAL] = 0.0
        self.src, self.dst = (GOAL, START) if backward else (START, GOAL)
        self._stage_mask: np.ndarray | None = None
        self.exact_tests = 0  # exact single-gear tests run by this planner (budget max_exact)

    # -- the real segment of a search step --------------------------------------------------------
    def real(self, x: int, y: int, d: int) -> tuple[int, int, int]:
        """(from, to, gear) of the real segment that the search step x -> y in search gear d is."""
        return (y, x, -d) if self.backward else (x, y, d)

    def _banned_edge(self, a: int, b: int, d: int) -> bool:
        pa, pb = self.g.poses[a], self.g.poses[b]
        dp, dh = self.p.similar_position, self.p.similar_heading
        for ba, bb, gear in self.p.banned_edges:
            if gear == d and similar(pa[None], ba, dp, dh)[0] and similar(pb[None], bb, dp, dh)[0]:
                return True
        return False

    def _in_box(self, u: int, box: tuple[float, float, float, float]) -> bool:
        x, y = self.goal_frame[u]
        return box[0] <= x <= box[1] and box[2] <= y <= box[3]

    def _stage_ok(self, u: int) -> bool:
        """Knowledge rules on the last staging pose (the start of the final segment)."""
        if u == START:
            return True
        if self.c.stage_box is not None and not self._in_box(u, self.c.stage_box):
            return False
        if any(self._in_box(u, box) for box in self.c.stage_boxes_forbidden):
            return False
        if self.side is None:
            return True
        far = self.side[u] > 0.0
        openest = self.g.clearance[u] >= 0.5 * self.o.anchor_clearance_good
        label = {"far_side": far, "near_side": not far, "open_side": openest}
        if self.c.stage is not None and not label.get(self.c.stage, True):
            return False
        return not any(label.get(s, False) for s in self.c.stage_forbidden)

    def _allowed(self, x: int, y: int, d: int) -> bool:
        """Mode and staging rules on the real segment of the step x -> y."""
        a, b, gear = self.real(x, y, d)
        if a == START and gear not in self.c.first_modes:
            return False
        if b == GOAL and (gear not in self.c.final_modes or not self._stage_ok(a)):
            return False
        return True

    def _allowed_many(self, x: int, ys: np.ndarray, d: int) -> np.ndarray:
        if self._stage_mask is None:
            self._stage_mask = np.array([self._stage_ok(u) for u in range(len(self.g))])
        gear = -d if self.backward else d
        if (x == START and not self.backward) or (x == GOAL and self.backward):
            first = x == START
            if gear not in (self.c.first_modes if first else self.c.final_modes):
                return np.zeros(len(ys), dtype=bool)
            ok = np.ones(len(ys), dtype=bool) if first else self._stage_mask[ys]
        else:
            ok = np.ones(len(ys), dtype=bool)
        ends = ys == self.dst
        if np.any(ends):
            ok[ends] = self._allowed(x, self.dst, d)
        return ok

    def _extra(self, x: int, y: int, d: int) -> float:
        """Costs of the step x -> y besides length, segment and gear change, known before testing."""
        a, b, gear = self.real(x, y, d)
        cost = float(self.node_cost[y])
        if b == GOAL:
            cost += self.p.final_mode_cost.get(gear, 0.0)
        return cost

    def edge_cost(self, x: int, y: int, d: int, prev: int, r: Reach) -> float:
        o = self.o
        cost = r.length + o.segment_cost + self._extra(x, y, d)
        if prev != 0 and prev != d:
            cost += o.gear_change_cost
        if r.feasible:
            cost += o.edge_clearance_cost * float(np.clip(1.0 - r.clearance / o.edge_clearance_good, 0.0, 1.0))
        else:
            cost += (o.overlap_cost * r.colliding + o.hotspot_cost * r.intrusion
                     + o.edge_clearance_cost + o.tight_cost)
        a, b, _ = self.real(x, y, d)
        if b == GOAL:
            cost += o.goal_turn_cost * self.goal_confinement * r.turn
        return cost

    def _screen(self, x: int):
        """Screens of every connection touching node ``x`` (cached on the graph): for the forward
        guesses x -> y and y -> x, arrays over all nodes y of (passes, length, factor, colliding)
        (see :meth:`Connector.screen`)."""
        if x not in self.g.screens:
            conn = self.cache.connector
            poses = self.g.poses
            n = len(poses)
            near = np.hypot(poses[:, 0] - poses[x, 0], poses[:, 1] - poses[x, 1]) <= self.o.max_edge_length
            near[x] = False
            sel = np.flatnonzero(near)
            both = []
            for outgoing in (True, False):
                arrays = [np.zeros(n, dtype=bool), np.full(n, np.inf), np.full(n, conn.factors[0]), np.full(n, np.inf)]
                if len(sel):
                    for arr, val in zip(arrays, conn.screen(poses[x], poses[sel], outgoing, self.o.max_edge_length)):
                        arr[sel] = val
                both.append(tuple(arrays))
            self.g.screens[x] = tuple(both)
        return self.g.screens[x]

    def _radius(self, node: int) -> float:
        o = self.o
        return max(o.terminal_r_min, min(o.terminal_eps, o.terminal_k * float(self.g.clearance[node])))

    # -- search ----------------------------------------------------------------------------------
    def search(self, deadline: float | None = None) -> tuple[CandidatePlan | None, SearchStats]:
        """The cheapest plan under the constraints and penalties, or ``None``.

        Lazy (LazySP-style): the A* prices every connection from the vectorised screen and
        cheap estimates -- a connection whose guess certainly collides is not excluded but costs
        ``overlap_cost`` per metre of certain overlap, so that a plan is always found
        when one exists at all, while clean connections are strongly preferred. The plan it finds
        is then checked connection by connection with the exact test (:meth:`EdgeCache.reach`,
        margin ``edge_margin``); a connection whose exact result is worse than its estimate is
        re-priced with it (its exact overlap at zero margin) and the A* runs again, until the
        plan it returns is priced exactly (at most ``max_restarts`` passes, within the budget)."""
        o = self.o
        t0 = time.perf_counter()
        exact: dict[tuple, Reach] = self.cache.exact_prices.setdefault(self.p.hotspots, {})
        total_exp = total_est = 0
        status = "exhausted"
        best = None
        weight = o.heuristic_weight
        for _ in range(o.max_restarts):
            plan, exp, est, status = self._astar(deadline, exact, o.max_evaluations - total_est, weight)
            if plan is None and status == "budget" and best is None and weight < GREEDY_WEIGHT:
                # out of budget before any plan: one greedy pass (much larger heuristic weight)
                plan, exp2, est2, status = self._astar(deadline, exact, GREEDY_BUDGET, GREEDY_WEIGHT)
                exp, est, weight = exp + exp2, est + est2, GREEDY_WEIGHT
            total_exp += exp
            total_est += est
            if plan is None:
                break
            plan, changed = self._verify(plan, exact)
            if best is None or plan.cost < best.cost:
                best = plan
            if not changed:
                return plan, SearchStats(total_exp, total_est, time.perf_counter() - t0, "found")
            if total_est >= o.max_evaluations or (deadline is not None and time.perf_counter() > deadline):
                status = "budget"
                break
        else:
            status = "budget"
        # out of budget before the prices settled: the cheapest exactly priced plan seen
        return best, SearchStats(total_exp, total_est, time.perf_counter() - t0, status if best is None else "found")

    def _verify(self, plan: CandidatePlan, exact: dict) -> tuple[CandidatePlan, bool]:
        """Exact test of every connection of ``plan``: the plan with exact :class:`Reach` records,
        and whether some connection turned out worse than estimated (then re-priced in ``exact``)."""
        keys = self.g.keys
        steps, changed = [], False
        prev = START
        for st in plan.steps:
            a, b, d = prev, st.node, st.direction
            key = (keys[a], keys[b], d)
            if key in exact:
                r = exact[key]
            else:
                r = self._exact(a, b, d, exact)
                if ((not r.feasible and st.reach.feasible) or r.colliding > st.reach.colliding + 1e-9
                        or r.intrusion > st.reach.intrusion + 1e-9):
                    changed = True
            steps.append(replace(st, reach=r))
            prev = st.node
        relaxed = any(not s.reach.feasible for s in steps)
        # re-price with the exact records (the robustness terms are kept from the search)
        priced, prev_node, prev_gear = [], START, 0
        for old, new in zip(plan.steps, steps):
            x, y, d = self._search_step(prev_node, new.node, new.direction)
            delta = self.edge_cost(x, y, d, prev_gear, new.reach) - self.edge_cost(x, y, d, prev_gear, old.reach)
            priced.append(replace(new, cost=new.cost + delta))
            prev_node, prev_gear = new.node, new.direction
        return replace(plan, steps=tuple(priced), relaxed=relaxed, cost=float(sum(p.cost for p in priced))), changed

    def _exact(self, a: int, b: int, d: int, exact: dict) -> Reach:
        """Exact record of the real segment a -> b (kept in ``exact``): the margin test; if it fails,
        the overlap at ``overlap_margin`` and the hot-spot intrusion, which price it."""
        o = self.o
        poses, keys, clear = self.g.poses, self.g.keys, self.g.clearance
        ends = (float(clear[a]), float(clear[b]))
        r = self.cache.reach(keys[a], keys[b], poses[a], poses[b], d, o.edge_margin, self.p.hotspots,
                             o.max_edge_length, ends, False)
        if not r.feasible:
            r = self.cache.reach(keys[a], keys[b], poses[a], poses[b], d, o.overlap_margin, self.p.hotspots,
                                 o.max_edge_length, ends, True)
            r = replace(r, feasible=False)
        exact[(keys[a], keys[b], d)] = r
        self.exact_tests += 1
        return r

    def _near_hotspot(self, a: int, b: int, length: float) -> bool:
        """Whether a hot spot may constrain a guess of ``length`` between nodes a and b (the guess
        stays within length / 2 of their midpoint)."""
        if not self.p.hotspots:
            return False
        mid = 0.5 * (self.g.poses[a, :2] + self.g.poses[b, :2])
        reach = 0.5 * length + self.cache.connector.free.vehicle.circumradius
        return any(math.hypot(h.point[0] - mid[0], h.point[1] - mid[1]) <= reach + h.reach for h in self.p.hotspots)

    def _search_step(self, a: int, b: int, gear: int) -> tuple[int, int, int]:
        """The search step (x, y, d) of the real segment a -> b in ``gear`` (inverse of :meth:`real`)."""
        return (b, a, -gear) if self.backward else (a, b, gear)

    def _astar(self, deadline: float | None, exact: dict, budget: int, w: float) -> tuple[CandidatePlan | None, int, int, str]:
        """One lazy A* pass (heuristic weight ``w``); returns (plan or None, expansions, estimates, status)."""
        o = self.o
        keys = self.g.keys
        n = len(self.g)
        src, dst = self.src, self.dst
        counter = itertools.count()
        heap: list = []
        # search states: (node, search gear of the step into it, segments, gear changes)
        states: list[tuple[int, int, int, int]] = [(src, 0, 0, 0)]
        g_cost: list[float] = [0.0]
        parent: list[int] = [-1]
        via: list[Reach | None] = [None]
        closed: dict[tuple[int, int], list[tuple[int, int, float]]] = {}
        estimated = 0
        expansions = 0
        h = self.h
        node_extra = self.node_cost
        idx = np.arange(n)

        def successors(sid: int):
            x, gear, k, changes = states[sid]
            if k >= self.max_segments:
                return None
            scr = self._screen(x)
            mask = self.usable & (idx != x) & (idx != src)
            if k + 1 == self.max_segments:
                mask &= idx == dst
            elif self.sequence is not None:
                mask &= idx != dst  # an exact sequence ends at its last segment only
            gears = (1, -1)
            if self.sequence is not None:  # the gear of the next step is fixed by the sequence
                real = self.sequence[len(self.sequence) - 1 - k] if self.backward else self.sequence[k]
                gears = (-real if self.backward else real,)
            out_f, out_y, out_d = [], [], []
            for d in gears:
                # the real segment's guess is the forward Dubins path x -> y for d = +1, y -> x for
                # d = -1, in either search direction; the screen gives its length and overlap
                passes, dist, _, colliding = scr[0] if d > 0 else scr[1]
                cand = np.flatnonzero(mask & (dist <= o.max_edge_length) & np.isfinite(colliding))
                ch = changes + (1 if gear not in (0, d) else 0)
                if self.c.max_gear_changes is not None and ch > self.c.max_gear_changes:
                    continue
                cd = cand
                if x in (START, GOAL):  # the rules on the first / final real segment apply to every step
                    cd = cd[self._allowed_many(x, cd, d)]
                elif np.any(cd == dst) and not self._allowed(x, dst, d):
                    cd = cd[cd != dst]
                if len(cd) == 0:
                    continue
                overlap = np.where(passes[cd], 0.0, o.overlap_cost * colliding[cd] + o.edge_clearance_cost
                                   + o.tight_cost)
                f = (g_cost[sid] + dist[cd] + o.segment_cost + (o.gear_change_cost if gear not in (0, d) else 0.0)
                     + node_extra[cd] + overlap + w * h[cd])
                out_f.append(f)
                out_y.append(cd)
                out_d.append(np.full(len(cd), d))
            if not out_f:
                return None
            f, ys, ds = np.concatenate(out_f), np.concatenate(out_y), np.concatenate(out_d)
            order = np.lexsort((ds, ys, f))
            return list(zip(f[order].tolist(), ys[order].tolist(), ds[order].tolist()))

        def push_generator(sid: int):
            succ = successors(sid)
            if succ:
                heapq.heappush(heap, (succ[0][0], next(counter), "gen", sid, succ, 0))

        push_generator(0)
        status = "exhausted"
        while heap:
            if (expansions >= o.max_expansions or estimated >= budget
                    or (deadline is not None and time.perf_counter() > deadline)):
                status = "budget"
                break
            f, _, kind, *rest = heapq.heappop(heap)
            if kind == "gen":
                sid, succ, i = rest
                _, y, d = succ[i]
                heapq.heappush(heap, (f, next(counter), "lb", sid, y, d))
                if i + 1 < len(succ):
                    heapq.heappush(heap, (succ[i + 1][0], next(counter), "gen", sid, succ, i + 1))
                continue
            sid = rest[0]
            x, gear = states[sid][0], states[sid][1]
            if kind == "lb":  # screened bound -> estimated (or exactly known) connection and its cost
                _, y, d = rest
                a, b, rg = self.real(x, y, d)
                if self.p.banned_edges and self._banned_edge(a, b, rg):
                    continue
                r = exact.get((keys[a], keys[b], rg))
                if r is None:
                    r = self._estimate(x, y, d, a, b, rg)
                    estimated += 1
                    if (r.feasible and (r.clearance < o.exact_below or self._near_hotspot(a, b, r.length))
                            and self.exact_tests < o.max_exact):
                        r = self._exact(a, b, rg, exact)  # the estimate cannot tell: test it now
                robustness = self._robust(sid, x, y, d, r, states, parent, via) if r.feasible else 2
                extra = {0: 4.0 * o.fragile_cost, 1: o.fragile_cost}.get(robustness, 0.0)
                gc = g_cost[sid] + self.edge_cost(x, y, d, gear, r) + extra
                heapq.heappush(heap, (gc + w * h[y], next(counter), "done", sid, y, d, r, gc))
                continue
            # "done": a new state
            _, y, d, r, gc = rest
            _, _, k, changes = states[sid]
            nk, nch = k + 1, changes + (1 if gear not in (0, d) else 0)
            exact_k = self.sequence is not None  # with a fixed sequence, fewer segments is not "better"
            if any((k2 == nk if exact_k else k2 <= nk) and c2 <= nch and cost2 <= gc + 1e-9
                   for k2, c2, cost2 in closed.get((y, d), [])):
                continue
            states.append((y, d, nk, nch))
            g_cost.append(gc)
            parent.append(sid)
            via.append(r)
            new = len(states) - 1
            expansions += 1
            if y == dst:
                plan = self._backtrack(new, states, parent, via, g_cost, expansions)
                if self._plan_banned(plan) or plan.gears in self.c.sequences_forbidden:
                    continue  # not closed: a different plan may still get there this way
                self.last_states = states
                return plan, expansions, estimated, "found"
            closed.setdefault((y, d), []).append((nk, nch, gc))
            push_generator(new)
        self.last_states = states  # for diagnosis: every state the search reached
        return None, expansions, estimated, status

    def _estimate(self, x: int, y: int, d: int, a: int, b: int, gear: int) -> Reach:
        """The screened connection of the step x -> y as an approximate :class:`Reach`."""
        passes, length, factor, colliding = self._screen(x)[0 if d > 0 else 1]
        if not passes[y]:
            return Reach(gear, False, float(factor[y]), float(length[y]), -math.inf, float(colliding[y]), math.inf)
        key = (self.g.keys[a], self.g.keys[b], gear, float(factor[y]))
        est = self.cache.estimates.get(key)
        if est is None:
            est = self.cache.connector.estimate(self.g.poses[a], self.g.poses[b], gear, float(factor[y]))
            self.cache.estimates[key] = est
        length_e, clearance, turn = est
        return Reach(gear, True, float(factor[y]), length_e, clearance, 0.0, turn)

    def _robust(self, sid: int, x: int, y: int, d: int, r: Reach, states, parent, via) -> int:
        """Robustness of the real segment that starts at an intermediate anchor, given how the
        previous real segment arrives there (see :meth:`EdgeCache.robust`): 2 robust over the
        whole terminal region, 1 only near the anchor (``ROBUST_NEAR`` of it), 0 not even there."""
        poses, keys = self.g.poses, self.g.keys
        if not self.backward:
            if x == START:
                return 2
            prev = states[parent[sid]][0]  # real previous segment prev -> x in gear states[sid][1]
            arrival, seg_from, seg_to, seg_gear, seg_reach = states[sid][1], x, y, d, r
        else:
            if x == GOAL:
                return 2
            # real segment y -> x (gear -d) arrives at x; x's real next segment is x -> w
            w_node = states[parent[sid]][0]
            arrival, prev = -d, y
            seg_from, seg_to, seg_gear, seg_reach = x, w_node, -states[sid][1], via[sid]
        if seg_reach is None or not seg_reach.feasible:
            return 2
        if self.g.nodes[seg_from].source == "pocket" and self.g.nodes[seg_to].source in ("pocket", "goal"):
            # a shuffle move inside the goal pocket: a guess that loops from a drifted start would
            # overlap the slot, so the OCP takes its short Hermite guess instead (docs/ocp.md)
            return 2
        turn = float(wrap_angle(poses[seg_from, 2] - poses[prev, 2]))
        sign = 0.0 if abs(turn) < 1e-6 else math.copysign(1.0, turn)
        args = (keys[seg_from], keys[seg_to], poses[seg_from], poses[seg_to], seg_gear, seg_reach, arrival, sign)
        radius, tol = self._radius(seg_from), self.o.terminal_heading_tol
        if self.cache.robust(*args, radius, tol):
            return 2
        return 1 if self.cache.robust(*args, ROBUST_NEAR * radius, ROBUST_NEAR * tol) else 0

    def _backtrack(self, sid, states, parent, via, g_cost, expansions) -> CandidatePlan:
        chain = []
        while parent[sid] >= 0:
            node, d, _, _ = states[sid]
            chain.append((states[parent[sid]][0], node, d, via[sid], g_cost[sid] - g_cost[parent[sid]]))
            sid = parent[sid]
        chain.reverse()  # search order: src -> ... -> dst
        if self.backward:
            steps = [PlanStep(x, -d, r, c) for (x, y, d, r, c) in reversed(chain)]
        else:
            steps = [PlanStep(y, d, r, c) for (x, y, d, r, c) in chain]
        relaxed = any(not s.reach.feasible for s in steps)
        return CandidatePlan(tuple(steps), float(sum(s.cost for s in steps)), relaxed, expansions)

    def _plan_banned(self, plan: CandidatePlan) -> bool:
        """Whether ``plan`` repeats a banned plan: same gears and every intermediate anchor similar."""
        anchors = self.g.poses[[s.node for s in plan.steps[:-1]]]
        for gears, banned in self.p.banned_plans:
            if gears != plan.gears:
                continue
            if len(banned) == 0 or all(similar(anchors[i:i + 1], banned[i], self.p.similar_position,
                                                 self.p.similar_heading)[0] for i in range(len(banned))):
                return True
        return False
