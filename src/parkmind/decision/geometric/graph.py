"""The search graph of the geometric decider and the records that flow through the search.

:class:`Graph` holds the start (node 0), the goal (node 1) and the staging-pose candidates, with
their footprint clearances, lower bounds of the distance to the goal and a per-node cache of
connection screens. :class:`EdgeCache` keeps every exact single-gear test, estimate and
robustness result of one scene, keyed by the poses (not the node numbers), so revisions that add
candidates reuse them. :class:`Constraints` (knowledge rules) and :class:`Penalties` (revision
after failures) shape the ranking; :class:`CandidatePlan` is what the search returns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import ompl.base as ob

from parkmind.decision.geometric.candidates import Candidate
from parkmind.decision.geometric.heuristic import GoalDistance
from parkmind.decision.geometric.reach import OMPL_BOUND, Connector, HotSpot, Reach
from parkmind.scene.pose import wrap_angle

START, GOAL = 0, 1  # node indices of the start and the goal in every graph
ROBUST_LOOP_FRACTION = 0.3  # [-] a perturbed guess longer by this fraction of a full circle counts as a loop
ROBUST_NEAR = 0.3  # [-] fraction of the terminal region a connection must at least be robust over


def rs_distance(a, poses: np.ndarray, r_min: float) -> np.ndarray:
    """Reeds-Shepp distance [m] from pose ``a`` to each of ``poses`` ``(N, 3)`` (OMPL)."""
    rs = ob.ReedsSheppStateSpace(r_min)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-OMPL_BOUND)
    bounds.setHigh(OMPL_BOUND)
    rs.setBounds(bounds)
    sa, sb = rs.allocState(), rs.allocState()
    sa.setX(float(a[0])), sa.setY(float(a[1])), sa.setYaw(float(a[2]))
    out = np.empty(len(poses))
    for i, p in enumerate(np.atleast_2d(poses)):
        sb.setX(float(p[0])), sb.setY(float(p[1])), sb.setYaw(float(p[2]))
        out[i] = rs.distance(sa, sb)
    return out


@dataclass(frozen=True)
class Constraints:
    """Hard rules on the mode sequence (from knowledge tags); ``None`` = free."""

    final_modes: frozenset[int] = frozenset({1, -1})
    first_modes: frozenset[int] = frozenset({1, -1})
    max_segments: int | None = None
    max_gear_changes: int | None = None
    stage: str | None = None  # "far_side", "near_side", "open_side": where the last staging pose lies
    stage_forbidden: frozenset[str] = frozenset()
    stage_box: tuple[float, float, float, float] | None = None  # [m] x0, x1, y0, y1 in the goal frame
    stage_boxes_forbidden: tuple[tuple[float, float, float, float], ...] = ()  # [m] boxes it must avoid
    sequences_first: tuple[tuple[int, ...], ...] = ()  # gear sequences (+1/-1) searched before the free search
    sequences_forbidden: frozenset[tuple[int, ...]] = frozenset()  # gear sequences never proposed
    sequence: tuple[int, ...] | None = None  # this search proposes exactly this gear sequence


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
    relaxed: bool  # some segment's guess misses the margin (the OCP has to push it clear)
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
        self.screens: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}  # node -> screen
        # [m] lower bound of the path length to the goal: Reeds-Shepp (kinematics, no obstacles)
        # or the free-space distance of the reference point (obstacles, no kinematics)
        self.to_goal = np.maximum(rs_distance(self.poses[GOAL], self.poses, r_min), self.ground)

    def rs_from(self, i: int) -> np.ndarray:
        """Reeds-Shepp distance [m] from node ``i`` to every node."""
        return rs_distance(self.poses[i], self.poses, self.r_min)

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
        self._robust: dict[tuple, bool] = {}
        self.exact_prices: dict[tuple, dict] = {}  # hot spots -> {connection: exact Reach} found worse than estimated
        self.estimates: dict[tuple, tuple[float, float, float]] = {}  # cheap (length, clearance, turn) per guess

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
            turns = (-turn_sign * heading_tol,) if turn_sign else (heading_tol, -heading_tol)
            perturbed = [(a[0] + back[0], a[1] + back[1], a[2])]
            for dth in turns:  # an S-curve (no net turn) may end off either way
                perturbed += [(a[0], a[1], a[2] + dth), (a[0] + back[0], a[1] + back[1], a[2] + dth)]
            for p in perturbed:
                length = c.length(b, p, r.factor) if d < 0 else c.length(p, b, r.factor)
                if length > r.length + slack:
                    ok = False
                    break
            self._robust[key] = ok
        return self._robust[key]

    def __len__(self) -> int:
        return len(self._reach)


def similar(poses: np.ndarray, pose: np.ndarray, dpos: float, dth: float) -> np.ndarray:
    return (np.hypot(poses[:, 0] - pose[0], poses[:, 1] - pose[1]) < dpos) & (np.abs(wrap_angle(poses[:, 2] - pose[2])) < dth)


@dataclass(frozen=True)
class SearchStats:
    """What one search cost: states expanded, connections estimated, wall time, outcome."""

    expansions: int
    edges_evaluated: int
    time: float  # [s]
    status: str  # "found", "exhausted" (no plan in the graph), "budget"
