"""Multi-point-turn search: chains of stops out of one end that meet the other side's candidates.

The back-and-forth trees of :mod:`.candidates` keep a beam of ``swing_beam`` poses per level, so
a long maneuver (turn around in a dead end, back out of a lane and pass under a partition) needs
every one of its 4-8 stops to survive the beam, and each stop must be the exact end of the move
before it: the segment OCP starts each segment where the last one ended, and a stop 0.5 m off
the right one is often not single-gear reachable in a confined space.

This module grows the same vocabulary of moves best-first instead of level by level. A node is a
*stop* (where the car changes gear or pauses); a move out of it is one single-gear sweep: a
straight of ``STRAIGHTS``, then an arc at the curvatures of the OCP's Dubins guesses (1 and
1/1.3 of full lock, both sides), or one straight, driven until the footprint would come within
``swing_margin`` of the scene, with stops shortly before the blocking point, ``tight_stop``
before it, and at every ``MARK`` of heading change on the way (where a driver stops to shift
when the car is turned enough). A move continues in the other gear (a cusp) or the same one.
Nodes are ordered by ``f = travel + MANEUVER_WEIGHT x lower bound to the other end`` (the
larger of the Reeds-Shepp and the free-space distance, as in the planner's heuristic); an
expanded node, or a child closer to the other end than any before, *joins* when one of the
``JOIN_TRIES`` shortest screened single-gear connections to a target within ``JOIN_RADIUS``
keeps ``edge_margin`` (strong) or ``JOIN_MARGIN`` (weak) (:meth:`Connector.reach`).

:func:`multi_point_turns` runs two searches: out of the goal (time-reversed, like the goal-side
tree) towards the start-side poses, then out of the start towards the goal-side poses and every
stop of the goal search (each reaches the goal along its chain). The stops of the joined chains,
with the goal chains they meet, and of the chains that end closest to the other end become
candidates (sources ``"maneuver"`` and ``"maneuver-goal"``); the planner decides whether to
use them. A search ends after ``maneuver_chains`` strong joins, ``WEAK_FACTOR`` times as many
joins, or ``maneuver_budget`` expansions (``maneuver_extend`` while nothing has joined; the search out
of the goal ``maneuver_goal_extend``: its stops are what the search out of the start joins, and a
turn-around in front of a bay can take thousands of them).

Every node is a stop of arcs the car drives; the moves between them are left to the OCP, and no
dense path is sampled for anchors (it is not Hybrid A*: there is no lattice of short primitives
and no analytic expansion; the search is over where to stop and shift).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

import numpy as np

from parkmind.deadline import current_deadline
from parkmind.decision.geometric.candidates import BACKOFF, Candidate, CandidateBuilder, arc_poses
from parkmind.decision.geometric.graph import rs_distance
from parkmind.decision.geometric.heuristic import GoalDistance
from parkmind.decision.geometric.reach import Connector
from parkmind.scene.pose import wrap_angle

MARK = math.radians(30.0)  # [rad] a move also offers a stop at every this much heading change
MANEUVER_WEIGHT = 2.5  # [-] f = travel + w x lower bound to the other end
CELL = 0.25  # [m] stops closer than this ...
CELL_HEADING = math.radians(6.0)  # [rad] ... and with headings closer than this are one node
TARGET_HEADING = math.radians(24.0)  # [rad/m] heading cell of the start search's targets per metre of position cell
JOIN_TRIES = 3  # [-] exact tests of the shortest screened connections per expanded node
JOIN_RADIUS = 12.0  # [m] targets farther than this (straight-line) are not tried (a join is a short move)
JOIN_MARGIN = 0.02  # [m] clearance a weak join keeps (below edge_margin: the planner prices the rest)
WEAK_FACTOR = 3  # [-] the search stops at ``chains`` strong joins or this many times as many joins
MIN_MOVE = 0.30  # [m] shorter moves are not stops (fragile)
STEP = 0.15  # [m] footprint sampling along a move (the stops are this precise)
STRAIGHTS = (0.0, 1.5, 3.5)  # [m] a move may start with a straight of this length, then the arc
JOIN_SLACK = 2.0  # [m] see ManeuverSearch.grow(join_expanded=False)
DEADLINE_EVERY = 4  # [-] expansions between two looks at the planning deadline


@dataclass
class Tree:
    """A grown tree of stops: node 0 is the root; ``gear`` is that of the move into a node."""

    poses: list
    parent: list
    gear: list
    notes: list
    depth: list
    joined: list = field(default_factory=list)  # (node, target index), strong joins first
    strong: int = 0  # joins that keep edge_margin
    expansions: int = 0
    bound: np.ndarray | None = None  # [m] lower bound to the other end, per node
    state: tuple | None = None  # where the best-first search stopped (to continue it)

    def add(self, pose, parent: int, gear: int, note: str) -> int:
        self.poses.append(pose)
        self.parent.append(parent)
        self.gear.append(gear)
        self.notes.append(note)
        self.depth.append(self.depth[parent] + 1)
        return len(self.poses) - 1

    def join(self, node: int, target: int, strong: bool) -> None:
        if strong:
            self.joined.insert(self.strong, (node, target))
            self.strong += 1
        else:
            self.joined.append((node, target))

    def chain(self, node: int) -> list[int]:
        """Nodes from the root's first child to ``node``."""
        out = []
        while node > 0:
            out.append(node)
            node = self.parent[node]
        return out[::-1]


def _prefix(ok: np.ndarray) -> int:
    """Number of leading True values."""
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if len(bad) else len(ok)


class ManeuverSearch:
    """Best-first search over stops out of ``root`` towards ``targets`` (see module docstring)."""

    def __init__(self, builder: CandidateBuilder, connector: Connector, options):
        self.b = builder
        self.c = connector
        self.o = options
        kmax = builder.kmax
        self.kappas = [0.0] + [s * kmax / f for f in options.radius_factors[:2] for s in (1.0, -1.0)]
        self.last_goal_tree: Tree | None = None  # the last search out of the goal (to resume it)

    def moves(self, pose: np.ndarray, gear: int, relief: float):
        """Stops of single-gear moves out of ``pose`` in ``gear``: ``(pose, length, note)``. A move
        is a straight of ``STRAIGHTS`` then an arc (or one straight), all footprint tests batched."""
        o = self.o
        paths = []  # (straight, kappa, poses, arc start index, step)
        for straight in STRAIGHTS:
            for kappa in (self.kappas if straight == 0.0 else self.kappas[1:]):
                length = (o.rollout_max_length if kappa == 0.0
                          else min(o.rollout_max_length - straight, o.rollout_max_turn / abs(kappa)))
                if straight > 0.0:
                    line = arc_poses(pose, gear, 0.0, straight, STEP)
                    arc = arc_poses(line[-1], gear, kappa, length, STEP)
                    poses, first = np.vstack([line, arc[1:]]), len(line) - 1
                else:
                    poses, first = arc_poses(pose, gear, kappa, length, STEP), 0
                paths.append((straight, kappa, poses, first, length / max(len(poses) - 1 - first, 1)))
        allp = np.vstack([p[2] for p in paths])
        bounds = np.cumsum([0] + [len(p[2]) for p in paths])
        s_all = np.concatenate([np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p[2][:, :2], axis=0).T))])
                                for p in paths])
        ok = ~self.b.free.surely_hit(allp)
        cut = np.array([b0 + _prefix(ok[b0:b1]) for b0, b1 in zip(bounds[:-1], bounds[1:])])
        todo = np.concatenate([np.arange(b0, c) for b0, c in zip(bounds[:-1], cut)]).astype(int)
        free = np.zeros(len(allp), dtype=bool)
        if len(todo):
            margins = np.where(s_all[todo] <= relief, 0.0, o.swing_margin)
            free[todo] = self.b.free.free_many(allp[todo], margins)
        out = []
        for (straight, kappa, poses, first, step), b0, b1 in zip(paths, bounds[:-1], bounds[1:]):
            n = _prefix(free[b0:b1])
            if straight > 0.0 and n <= first:
                continue  # the straight itself is blocked
            blocked = n < len(poses)
            back = int(round(min(BACKOFF, 0.25 * (n - 1 - first) * step) / STEP)) if blocked else 0
            idx = {n - 1 - back}
            if blocked and o.tight_stop > 0.0:
                idx.add(n - 1 - int(round(o.tight_stop / STEP)))
            if kappa != 0.0:
                turned = np.abs(poses[first:n, 2] - poses[first, 2])
                marks = np.searchsorted(turned, np.arange(MARK, turned[-1] + 1e-9, MARK)) if len(turned) else []
                idx |= {first + int(i) for i in marks if first + i < n}
            gear_word = "forward" if gear > 0 else "reverse"
            side = "straight" if kappa == 0.0 else ("left" if kappa * gear > 0 else "right")
            lock = "" if kappa == 0.0 else f" at {abs(kappa) / self.b.kmax:.0%} lock"
            pre = f"{straight:.1f} m straight, then " if straight > 0.0 else ""
            for i in sorted(idx):
                if i <= first or s_all[b0 + i] < MIN_MOVE:
                    continue
                arc_len = s_all[b0 + i] - s_all[b0 + first]
                out.append((poses[i].copy(), float(s_all[b0 + i]), f"{gear_word} {pre}{arc_len:.1f} m {side}{lock}"))
        return out

    def grow(self, root: np.ndarray, end: np.ndarray, field: GoalDistance, targets: np.ndarray,
             budget: int, chains: int, extended: int = 0, resume: "Tree | None" = None,
             join_expanded: bool = True) -> "Tree":
        """Best-first tree of stops out of ``root`` until ``chains`` nodes join ``targets`` ``(M, 3)``
        (poses that reach ``end`` by construction, ``end`` among them) or ``budget`` expansions
        (``extended`` while nothing has joined yet). ``resume``: a tree an earlier call grew with
        the same arguments, continued under the new limits (the same tree as growing it at once).
        Without ``join_expanded`` an expanded stop tries to join only if it is within
        ``JOIN_SLACK`` of the closest bound so far (children closer than any before always try):
        the long extension out of the goal, whose joins the search out of the start makes."""
        o = self.o
        r_min = self.b.scene.vehicle.min_turning_radius

        def bound(poses: np.ndarray) -> np.ndarray:
            return np.maximum(rs_distance(end, poses, r_min), field.distance(poses[:, :2]))

        if resume is not None and resume.state is not None:
            t = resume
            travel, hs, seen, heap, expansions, best_h = t.state
        else:
            t = Tree([np.asarray(root, dtype=float)], [-1], [0], [""], [0])
            travel = [0.0]
            hs = [float(bound(t.poses[0][None])[0])]
            seen: set[tuple] = {self._cell(t.poses[0])}
            heap = [(0.0, 0)]
            expansions = 0
            best_h = math.inf
        while (heap and t.strong < chains and len(t.joined) < WEAK_FACTOR * chains
               and (expansions < budget or (not t.joined and expansions < extended))):
            _, i = heapq.heappop(heap)
            expansions += 1
            if expansions % DEADLINE_EVERY == 0:
                current_deadline().check("the geometric decider's multi-point turn search")
            if i != 0 and (join_expanded or hs[i] <= best_h + JOIN_SLACK):
                k = self._joins(t.poses[i], t.gear[i], targets)
                if k is not None:
                    t.join(i, *k)
                    continue
            if t.depth[i] >= o.max_segments - 2:
                continue
            relief = 1.0 if i == 0 else 0.0
            gears = (1, -1) if i == 0 else (-t.gear[i], t.gear[i])
            kids = []
            for g in gears:
                for pose, length, note in self.moves(t.poses[i], g, relief):
                    key = self._cell(pose)
                    if key in seen:
                        continue
                    seen.add(key)
                    cost = length + (o.gear_change_cost if g != t.gear[i] and i != 0 else o.segment_cost)
                    kids.append((pose, g, travel[i] + cost, note))
            if not kids:
                continue
            h = bound(np.array([kid[0] for kid in kids]))
            for (pose, g, tr, note), hk in zip(kids, h):
                new = t.add(pose, i, g, note)
                travel.append(tr)
                hs.append(float(hk))
                if hk < best_h:  # closer to the other end than any stop before: try to join at once
                    best_h = float(hk)
                    k = self._joins(pose, g, targets)
                    if k is not None:
                        t.join(new, *k)
                        continue
                heapq.heappush(heap, (tr + MANEUVER_WEIGHT * float(hk), new))
        t.expansions = expansions
        t.bound = np.array(hs)
        t.state = (travel, hs, seen, heap, expansions, best_h)
        return t

    def candidates(self, t: "Tree", source: str, extra: list[int] = ()) -> list[Candidate]:
        """The stops of ``t``'s joined chains, of the chains to ``extra`` nodes, and of the chains to
        the stops closest to the other end (up to ``3 x maneuver_chains`` chains), as candidates."""
        o = self.o
        closest = [int(k) for k in np.lexsort((np.arange(len(t.poses)), np.round(t.bound, 3))) if k != 0]
        ends = [j for j, _ in t.joined] + list(extra)
        ends += closest[: max(0, 3 * o.maneuver_chains - len(ends))]
        out: list[Candidate] = []
        taken: set[int] = set()
        for j in ends:
            chain = t.chain(j)
            words = []
            for k in chain:
                words.append(t.notes[k])
                if k in taken:
                    continue
                taken.add(k)
                c = self.b.make(t.poses[k], source, t.depth[k], t.gear[chain[0]], "; ".join(words), t.gear[k])
                if c.clearance >= o.swing_margin:
                    out.append(c)
        return out

    def _joins(self, pose: np.ndarray, gear: int, targets: np.ndarray) -> tuple[int, bool] | None:
        """``(target, strong)``: a target that one single-gear connection from ``pose`` reaches
        keeping ``edge_margin`` (strong), else ``JOIN_MARGIN`` (the shortest screened ones are
        tested exactly); None if neither."""
        near = np.flatnonzero(np.hypot(targets[:, 0] - pose[0], targets[:, 1] - pose[1]) <= JOIN_RADIUS)
        if len(near) == 0:
            return None
        weak = None
        for d in (-gear, gear):
            passes, length, _, _ = self.c.screen(pose, targets[near], d > 0, JOIN_RADIUS * 1.5)
            for k in np.flatnonzero(passes)[np.argsort(length[passes], kind="stable")][:JOIN_TRIES]:
                if self.c.reach(pose, targets[near[k]], d, self.o.edge_margin).feasible:
                    return int(near[k]), True
                if weak is None and self.c.reach(pose, targets[near[k]], d, JOIN_MARGIN).feasible:
                    weak = int(near[k])
        return None if weak is None else (weak, False)

    @staticmethod
    def _cell(pose: np.ndarray) -> tuple:
        return (int(math.floor(pose[0] / CELL)), int(math.floor(pose[1] / CELL)),
                int(math.floor(float(wrap_angle(pose[2])) / CELL_HEADING)))


def multi_point_turns(search: ManeuverSearch, scene, to_goal: GoalDistance, to_start: GoalDistance,
                      start_side: np.ndarray, goal_side: np.ndarray, goal_extend: int | None = None,
                      resume: Tree | None = None) -> list[Candidate]:
    """Both searches: out of the goal (time-reversed) towards the start-side poses, then out of the
    start towards the goal-side poses and every stop of the goal tree (each reaches the goal
    along its chain); a start stop that joins a goal stop brings that stop's chain along. The search
    out of the goal expands up to ``goal_extend`` stops while none has joined (default
    ``maneuver_extend``, as the search out of the start); ``resume`` continues the goal tree of an
    earlier call (``search.last_goal_tree``) instead of growing it again."""
    o = search.o
    start, goal = scene.start.as_array(), scene.goal.as_array()
    extend = o.maneuver_extend if goal_extend is None else goal_extend
    back = search.grow(goal, start, to_start, start_side, o.maneuver_budget, o.maneuver_chains, extend, resume,
                       join_expanded=resume is None)
    search.last_goal_tree = back
    offset = len(goal_side)
    stops = np.array(back.poses[1:]).reshape(-1, 3)  # node k + 1 of the goal tree is stop k
    keep = _thin(stops, o.maneuver_target_cell)
    targets = np.vstack([goal_side, stops[keep]])
    fwd = search.grow(start, goal, to_goal, targets, o.maneuver_budget, o.maneuver_chains, o.maneuver_extend)
    met = [int(keep[k - offset]) + 1 for _, k in fwd.joined if k >= offset]
    return search.candidates(fwd, "maneuver") + search.candidates(back, "maneuver-goal", met)


def _thin(poses: np.ndarray, cell: float) -> np.ndarray:
    """Indices of ``poses`` ``(N, 3)`` that are the first in their cell of ``cell`` [m] and
    ``cell x TARGET_HEADING`` [rad] (all of them if ``cell`` is 0): the join screens of the start
    search cost per target, and neighbouring stops of the goal tree join alike."""
    if cell <= 0.0 or len(poses) == 0:
        return np.arange(len(poses))
    keys = np.column_stack([np.floor(poses[:, :2] / cell),
                            np.floor(wrap_angle(poses[:, 2]) / (cell * TARGET_HEADING))]).astype(np.int64)
    _, first = np.unique(keys, axis=0, return_index=True)
    return np.sort(first)
