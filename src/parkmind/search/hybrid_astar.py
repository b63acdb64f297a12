"""Hybrid A* (Dolgov, Thrun, Montemerlo, Diebel 2008) over (x, y, theta) cells for the bicycle.

Search. Nodes carry a continuous pose; the lattice (:class:`~parkmind.search.grid.StateGrid`)
only decides which node represents a cell (the cheapest one seen; a closed cell is never
reopened). Each expansion applies ``2 * n_steer`` arcs of ``primitive_length`` (forward and
reverse at ``n_steer`` steering angles in ``[-max_steer, max_steer]``), all collision-checked at
once by :class:`~parkmind.search.collision.SegmentChecker` with the conservative sweep rule of
:func:`~parkmind.search.collision.motions_ok`. Priority ``f = g + w * max(h_RS, h_hol)``: the
obstacle-free Reeds–Shepp length (OMPL) and the obstacle-aware 2-D grid distance
(:class:`~parkmind.search.grid.HolonomicHeuristic`).

Analytic expansion: from an expanded node the ``analytic_candidates`` shortest Reeds–Shepp paths
to the goal are sampled and checked like primitives (shortest first), every
``N = clamp(ceil(h_RS / analytic_scale), 1, analytic_interval)`` expansions; the first
collision-free one ends the search, so the path ends exactly at the goal.

Running out of ``time_budget`` (counted from the call, set-up included) or ``max_expansions``
gives status ``'budget_exhausted'``; an empty open list ``'no_path'`` (also when the 2-D heuristic
already shows the goal unreachable).
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from parkmind.kinematics import model_for
from parkmind.scene.scene import Scene
from parkmind.search.assemble import build_result, exact_clearance
from parkmind.search.collision import SegmentChecker, motions_ok
from parkmind.search.grid import HolonomicHeuristic, StateGrid
from parkmind.search.in_place import InPlaceSearch, build_in_place_result
from parkmind.search.options import HybridAStarOptions, HybridAStarResult
from parkmind.search.pieces import Piece, advance, compose, make_piece, rs_pieces, sample_pieces
from parkmind.search.reeds_shepp import OmplReedsShepp, reeds_shepp_paths

SUPPORTED_KINEMATICS = ("bicycle",)  # the motion primitives are bicycle arcs (turns_in_place models: in_place.py)
CAP_MARGIN = 0.05  # [m] clearance clip above the largest slack the sweep rule can need
SHOT_STRIDE = 8  # [-] analytic expansions are first screened on every 8th collision sample
# A collision-free Reeds-Shepp path is an obstacle-avoiding path of the reference point, so its
# length is at least about the 2-D grid distance h_hol (which overestimates by <= 8 % plus cell
# offsets): words shorter than (h_hol - SHOT_HOL_SLACK) / SHOT_HOL_FACTOR are not even sampled.
SHOT_HOL_FACTOR = 1.15  # [-]
SHOT_HOL_SLACK = 1.0  # [m]


class _Primitives:
    """Body-frame samples of the 2 * n_steer motion primitives and their base costs."""

    def __init__(self, scene: Scene, opt: HybridAStarOptions):
        veh = scene.vehicle
        self.max_steer = veh.max_steer
        steers = np.linspace(-veh.max_steer, veh.max_steer, opt.n_steer)
        steers[opt.n_steer // 2] = 0.0
        n = int(math.ceil(opt.primitive_length / opt.collision_step - 1e-9))
        frac = np.arange(1, n + 1) / n
        self.pieces: list[Piece] = []
        rel, sigma, cost = [], [], []
        for direction in (1, -1):
            for steer in steers:
                p = make_piece(direction, float(steer), opt.primitive_length, veh.wheelbase)
                self.pieces.append(p)
                rel.append(advance(np.zeros(3), direction * p.length * frac, p.curvature))
                sigma.append(direction * p.length / n)
                c = p.length * (opt.reverse_penalty if direction < 0 else 1.0)
                cost.append(c + opt.steer_penalty * p.length * abs(steer) / veh.max_steer)
        self.rel = np.array(rel)  # (M, n, 3)
        self.sigma = np.array(sigma)  # signed reference-point travel of one sample step [m]
        self.kappa = np.array([p.curvature for p in self.pieces])
        self.cost = np.array(cost)
        self.direction = np.array([p.direction for p in self.pieces])
        self.steer = np.array([p.steer for p in self.pieces])


class _Search:
    def __init__(self, scene: Scene, opt: HybridAStarOptions, start_clear: float, goal_clear: float):
        veh = scene.vehicle
        self.scene, self.opt = scene, opt
        self.goal = scene.goal.as_array()
        self.radius = veh.min_turning_radius
        # clearances above what the sweep rule can ask for never matter: clip them there
        worst_step = max(opt.collision_step, opt.knot_spacing)
        cap = opt.safety_margin + worst_step * (1.0 + veh.circumradius / veh.min_turning_radius) + CAP_MARGIN
        self.checker = SegmentChecker(scene, reach=opt.primitive_length, cap=cap)
        self.prims = _Primitives(scene, opt)
        self.grid = StateGrid(scene, opt.xy_resolution, opt.heading_bins)
        self.holo = HolonomicHeuristic(scene, scene.goal, opt.xy_resolution)
        self.rs = OmplReedsShepp(self.radius)
        self.start_clear, self.goal_clear = start_clear, goal_clear
        self.r_goal = min(opt.safety_margin, goal_clear)
        # every swept pose the sweep rule accepts keeps this clearance (start/goal may be closer)
        self.r_floor = min(opt.safety_margin, start_clear, goal_clear)
        self.root_slack = start_clear - min(opt.safety_margin, start_clear)
        # node storage (parallel lists)
        self.pose: list[np.ndarray] = []
        self.g: list[float] = []
        self.parent: list[int] = []
        self.prim: list[int] = []
        self.slack: list[float] = []
        self.h_rs: list[float] = []
        self.h_hol: list[float] = []
        self.key: list[int] = []

    def _add(self, pose, g, parent, prim, slack, h_rs, h_hol, key) -> int:
        self.key.append(key)
        self.h_hol.append(h_hol)
        self.pose.append(pose)
        self.g.append(g)
        self.parent.append(parent)
        self.prim.append(prim)
        self.slack.append(slack)
        self.h_rs.append(h_rs)
        return len(self.g) - 1

    def shot(self, node: int) -> list[Piece] | None:
        """Collision-free Reeds–Shepp pieces from ``node`` to the goal (the shortest of the
        ``analytic_candidates`` shortest words that passes), or None."""
        veh, opt = self.scene.vehicle, self.opt
        start = self.pose[node]
        shortest_possible = (self.h_hol[node] - SHOT_HOL_SLACK) / SHOT_HOL_FACTOR
        for path in reeds_shepp_paths(start, self.goal, self.radius, limit=opt.analytic_candidates):
            if path.length < shortest_possible:
                continue  # must cut through obstacles (see SHOT_HOL_FACTOR)
            pieces = rs_pieces(path, veh.max_steer, veh.wheelbase)
            if not pieces:
                return []
            samp = sample_pieces(start, pieces, opt.collision_step)
            poses = samp.poses[1:]
            coarse = poses[SHOT_STRIDE - 1 :: SHOT_STRIDE]
            idx = self.checker.in_box(*poses[:, :2].min(axis=0), *poses[:, :2].max(axis=0))
            if np.any(self.checker.lower_bounds(coarse, idx) < self.r_floor):
                continue  # cheap rejection on coarse samples (none of them can be accepted later)
            lb = self.checker.lower_bounds(poses, idx)
            lb[-1] = max(lb[-1], self.goal_clear)
            r = np.full(len(lb), opt.safety_margin)
            r[-1] = self.r_goal
            step_piece = samp.piece[:-1]
            sigma = samp.step[:-1] * np.array([pieces[i].direction for i in step_piece])
            kappa = np.array([pieces[i].curvature for i in step_piece])
            ok = motions_ok(self.checker, idx, start, self.slack[node], poses[None], (lb - r)[None, :],
                            sigma[None, :], kappa[None, :], opt.safety_margin)
            if ok[0]:
                return pieces
        return None

    def run(self, t0: float):
        """Search with the budget counted from ``t0`` (``time.perf_counter``). Returns
        ``(status, message, (head pieces, Reeds-Shepp tail pieces) or None, expansions)``."""
        opt, prims, grid = self.opt, self.prims, self.grid
        start = self.scene.start.as_array()
        h_hol0 = float(self.holo(np.array([start[0]]), np.array([start[1]]))[0])
        if not math.isfinite(h_hol0):
            why = "the goal is unreachable even for the inscribed disc of the footprint (2-D grid search)"
            return "no_path", why, None, 0
        h0 = self.rs.distance(start, self.goal)
        root_key = int(grid.keys(start[None, :])[0])
        root = self._add(start, 0.0, -1, -1, self.root_slack, h0, h_hol0, root_key)
        open_heap = [(opt.heuristic_weight * max(h0, h_hol0), 0, root)]
        best_g: dict[int, float] = {root_key: 0.0}
        closed: set[int] = set()
        counter, expansions, since_shot = 1, 0, opt.analytic_interval
        w, dmax = opt.heuristic_weight, prims.max_steer
        while open_heap:
            _, _, node = heapq.heappop(open_heap)
            pose, key = self.pose[node], self.key[node]
            if key in closed or self.g[node] > best_g.get(key, math.inf):
                continue
            closed.add(key)
            expansions += 1
            since_shot += 1
            if time.perf_counter() - t0 > opt.time_budget:
                why = f"time budget of {opt.time_budget} s exhausted after {expansions} expansions"
                return "budget_exhausted", why, None, expansions
            if expansions > opt.max_expansions:
                return "budget_exhausted", f"expansion budget of {opt.max_expansions} exhausted", None, expansions - 1
            every = min(opt.analytic_interval, max(1, math.ceil(self.h_rs[node] / opt.analytic_scale)))
            if since_shot >= every:
                since_shot = 0
                tail = self.shot(node)
                if tail is not None:
                    return "found", f"found after {expansions} expansions", (self._pieces(node), tail), expansions
            # children
            world = compose(pose, prims.rel)
            m, n = world.shape[:2]
            edges = self.checker.near(pose[0], pose[1])
            lb = self.checker.lower_bounds(world.reshape(-1, 3), edges).reshape(m, n)
            slack = lb - opt.safety_margin
            ok = motions_ok(self.checker, edges, pose, self.slack[node], world, slack, prims.sigma, prims.kappa,
                            opt.safety_margin)
            child = world[:, -1]
            keys = grid.keys(child)
            hh = self.holo(child[:, 0], child[:, 1])
            ok &= (keys >= 0) & np.isfinite(hh)
            p_dir = prims.direction[self.prim[node]] if self.prim[node] >= 0 else 0
            p_steer = prims.steer[self.prim[node]] if self.prim[node] >= 0 else 0.0
            g0 = self.g[node]
            for j in np.flatnonzero(ok):
                k = int(keys[j])
                if k in closed:
                    continue
                g = g0 + prims.cost[j] + opt.steer_change_penalty * abs(prims.steer[j] - p_steer) / dmax
                if p_dir != 0 and prims.direction[j] != p_dir:
                    g += opt.gear_change_penalty
                if best_g.get(k, math.inf) <= g:
                    continue
                best_g[k] = g
                h_rs = self.rs.distance(child[j], self.goal)
                c = self._add(child[j], g, node, int(j), float(slack[j, -1]), h_rs, float(hh[j]), k)
                heapq.heappush(open_heap, (g + w * max(h_rs, hh[j]), counter, c))
                counter += 1
        why = f"open list exhausted after {expansions} expansions: no path at this resolution"
        return "no_path", why, None, expansions

    def _pieces(self, node: int) -> list[Piece]:
        out = []
        while self.parent[node] >= 0:
            out.append(self.prims.pieces[self.prim[node]])
            node = self.parent[node]
        return out[::-1]


def plan_hybrid_astar(scene: Scene, options: HybridAStarOptions = HybridAStarOptions()) -> HybridAStarResult:
    """Plan from ``scene.start`` to ``scene.goal`` with Hybrid A*; never raises on search failure
    (see :class:`HybridAStarResult` for the statuses)."""
    t0 = time.perf_counter()
    model = model_for(scene.vehicle)
    if model.name not in SUPPORTED_KINEMATICS and not model.turns_in_place:
        return HybridAStarResult(False, "unsupported_vehicle",
                                 f"Hybrid A* plans for kinematics {', '.join(SUPPORTED_KINEMATICS)} and models that "
                                 f"turn in place; vehicle "
                                 f"{scene.vehicle.name!r} is {scene.vehicle.kinematics!r}", time=time.perf_counter() - t0)
    start_clear, why = exact_clearance(scene, scene.start)
    if start_clear <= 0.0:
        return HybridAStarResult(False, "start_in_collision", f"start pose is not collision-free: {why}",
                                 time=time.perf_counter() - t0)
    goal_clear, why = exact_clearance(scene, scene.goal)
    if goal_clear <= 0.0:
        return HybridAStarResult(False, "goal_in_collision", f"goal pose is not collision-free: {why}",
                                 time=time.perf_counter() - t0)
    if model.turns_in_place:
        return _plan_in_place(scene, options, start_clear, goal_clear, t0)
    search = _Search(scene, options, start_clear, goal_clear)
    status, message, pieces, expansions = search.run(t0)
    search_time = time.perf_counter() - t0
    if pieces is None:
        return HybridAStarResult(False, status, message, expansions=expansions, time=search_time,
                                 search_time=search_time)
    head, tail = pieces
    return build_result(scene, options, search, head, tail, message, expansions, t0, search_time)


def _plan_in_place(scene: Scene, options: HybridAStarOptions, start_clear: float, goal_clear: float,
                   t0: float) -> HybridAStarResult:
    """The search with in-place rotations (:mod:`parkmind.search.in_place`)."""
    search = InPlaceSearch(scene, options, start_clear, goal_clear)
    status, message, motions, expansions = search.run(t0)
    search_time = time.perf_counter() - t0
    if motions is None:
        return HybridAStarResult(False, status, message, expansions=expansions, time=search_time,
                                 search_time=search_time)
    return build_in_place_result(scene, options, search, motions, message, expansions, t0, search_time)
