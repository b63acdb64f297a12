"""Hybrid A* for platforms that turn in place (``KinematicModel.turns_in_place``, e.g. the unicycle).

Same lattice, 2-D heuristic, sweep rule and budgets as the bicycle search
(:mod:`parkmind.search.hybrid_astar`), different motions:

* **Translations**: forward and reverse arcs of ``primitive_length`` at ``n_steer`` curvatures in
  ``[-1 / ARC_RADIUS, 1 / ARC_RADIUS]`` (a unicycle follows any curvature; the time
  parametrisation slows down so that ``|omega| = |kappa v|`` stays within the yaw-rate limit). Cost
  as for the car with ``|kappa| * ARC_RADIUS`` in place of ``|delta| / max_steer``.
* **Rotations in place** by ``+-k`` heading cells, ``k`` in :data:`ROTATION_BINS`, with zero
  translation; cost ``rotation_weight * |angle|``. Collision: the footprint is sampled at
  intermediate headings every ``collision_step / R_c`` rad (``R_c`` the circumradius: no footprint
  point moves more than ``collision_step`` between samples) and the sweep rule of
  :mod:`parkmind.search.collision` is applied with travel ``R_c |d theta|`` per step (steps that
  fail it are split 4-fold, up to 3 times).
* **Analytic expansion**: rotate - straight - rotate to the goal (forward or reverse, cheaper
  first), every part checked as above; it replaces Reeds–Shepp (which needs ``R > 0``).

Priority ``f = g + w * max(h_shot, h_hol)`` with ``h_shot`` the obstacle-free cost of the cheaper
rotate-straight-rotate word. The trajectory stops between motions: every translation and
rotation is a rest-to-rest trapezoidal profile of ``v`` (and ``omega = kappa v``) or ``omega``,
knots every ``knot_spacing`` metres or ``knot_spacing / R_c`` radians, poses evaluated exactly.
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from parkmind.kinematics import model_for
from parkmind.scene.scene import Scene
from parkmind.search.assemble import knot_violations
from parkmind.search.collision import REFINE_LEVELS, REFINE_SPLIT, SegmentChecker, motions_ok
from parkmind.search.grid import HolonomicHeuristic, StateGrid
from parkmind.search.options import HybridAStarOptions, HybridAStarResult
from parkmind.search.pieces import Piece, advance, compose
from parkmind.trajectory import Trajectory

ARC_RADIUS = 1.0  # [m] tightest arc primitive (curvature 1 / ARC_RADIUS)
ROTATION_BINS = (3, 9, 18)  # [heading cells] in-place rotation primitives (15, 45, 90 deg at 72 cells)
CAP_MARGIN = 0.05  # [m] clearance clip above the largest slack the sweep rule can need
SHOT_HOL_FACTOR = 1.15  # [-] a collision-free straight shot is at least (h_hol - slack) / factor long
SHOT_HOL_SLACK = 1.0  # [m]
STANDSTILL = 1e-3  # [s] duration of the two-knot trajectory of an empty path


@dataclass(frozen=True, slots=True)
class Motion:
    """One motion of a turning-in-place platform: a translation (``direction`` +1 / -1, signed
    ``curvature`` [1/m], ``length`` [m] > 0) or a rotation in place (``direction`` 0, signed
    ``rotation`` [rad])."""

    direction: int
    curvature: float = 0.0  # [1/m]
    length: float = 0.0  # [m]
    rotation: float = 0.0  # [rad]


def motion_poses(start: np.ndarray, motion: Motion, frac: np.ndarray) -> np.ndarray:
    """Poses ``(n, 3)`` at fractions ``frac`` of ``motion`` from ``start`` (exact)."""
    if motion.direction == 0:
        out = np.repeat(np.asarray(start, dtype=float)[None, :], len(frac), axis=0)
        out[:, 2] += motion.rotation * frac
        return out
    return advance(start, motion.direction * motion.length * frac, motion.curvature)


def _count(motion: Motion, step: float, step_rad: float) -> int:
    amount = motion.length / step if motion.direction else abs(motion.rotation) / step_rad
    return max(1, int(math.ceil(amount - 1e-9)))


def sample_motions(start, motions: Sequence[Motion], step: float, step_rad: float):
    """Poses ``(K, 3)`` every <= ``step`` m / ``step_rad`` rad and the motion leaving each knot."""
    poses, owner, here = [np.asarray(start, dtype=float)[None, :]], [], np.asarray(start, dtype=float)
    for i, m in enumerate(motions):
        n = _count(m, step, step_rad)
        p = motion_poses(here, m, np.arange(1, n + 1) / n)
        poses.append(p)
        owner += [i] * n
        here = p[-1]
    owner.append(len(motions) - 1 if motions else 0)
    return np.concatenate(poses), np.array(owner, dtype=int)


def rotation_ok(checker: SegmentChecker, edges, pose, angle: float, slack_start: float, margin: float,
                step_rad: float, end=None, levels: int = REFINE_LEVELS) -> tuple[bool, float]:
    """Sweep rule for rotating ``pose`` in place by ``angle`` [rad] (module docstring). ``end``:
    ``(clearance, required)`` overriding the last sample (the goal). Returns ``(ok, end slack)``."""
    n = max(1, int(math.ceil(abs(angle) / step_rad - 1e-9)))
    poses = motion_poses(pose, Motion(0, rotation=angle), np.arange(1, n + 1) / n)
    slack = checker.lower_bounds(poses, edges) - margin
    if end is not None:
        slack[-1] = max(slack[-1] + margin, end[0]) - end[1]
    if slack_start < 0.0 or np.any(slack < 0.0):
        return False, float(slack[-1])
    chain = np.concatenate([[slack_start], slack])
    travel = checker.circumradius * abs(angle) / n
    for j in np.flatnonzero(chain[:-1] + chain[1:] < travel):
        if levels == 0:
            return False, float(slack[-1])
        start = pose if j == 0 else poses[j - 1]
        sub_end = (chain[j + 1] + (end[1] if end is not None and j == n - 1 else margin),
                   end[1] if end is not None and j == n - 1 else margin)
        ok, _ = rotation_ok(checker, edges, start, angle / n, float(chain[j]), margin,
                            abs(angle) / n / REFINE_SPLIT, sub_end, levels - 1)
        if not ok:
            return False, float(slack[-1])
    return True, float(slack[-1])


class _Primitives:
    def __init__(self, opt: HybridAStarOptions):
        kmax = 1.0 / ARC_RADIUS
        curvatures = np.linspace(-kmax, kmax, opt.n_steer)
        curvatures[opt.n_steer // 2] = 0.0
        n = int(math.ceil(opt.primitive_length / opt.collision_step - 1e-9))
        frac = np.arange(1, n + 1) / n
        self.translations: list[Motion] = []
        rel, sigma, cost = [], [], []
        for direction in (1, -1):
            for kappa in curvatures:
                m = Motion(direction, float(kappa), opt.primitive_length)
                self.translations.append(m)
                rel.append(motion_poses(np.zeros(3), m, frac))
                sigma.append(direction * m.length / n)
                c = m.length * (opt.reverse_penalty if direction < 0 else 1.0)
                cost.append(c + opt.steer_penalty * m.length * abs(kappa) / kmax)
        self.rel, self.sigma, self.cost = np.array(rel), np.array(sigma), np.array(cost)
        self.kappa = curvatures.tolist() * 2
        bin_width = 2.0 * math.pi / opt.heading_bins
        self.rotations = [Motion(0, rotation=s * k * bin_width) for k in ROTATION_BINS for s in (1, -1)]
        self.rotation_cost = [opt.rotation_weight * abs(m.rotation) for m in self.rotations]


def _wrap(angle: float) -> float:
    return math.remainder(angle, 2.0 * math.pi)


class InPlaceSearch:
    """The search state (also what :func:`parkmind.search.assemble` helpers need: checker, clearances)."""

    def __init__(self, scene: Scene, opt: HybridAStarOptions, start_clear: float, goal_clear: float):
        veh = scene.vehicle
        self.scene, self.opt = scene, opt
        self.goal = scene.goal.as_array()
        worst_step = max(opt.collision_step, opt.knot_spacing)
        cap = opt.safety_margin + worst_step * (1.0 + veh.circumradius / ARC_RADIUS) + CAP_MARGIN
        self.checker = SegmentChecker(scene, reach=opt.primitive_length, cap=cap)
        self.step_rad = opt.collision_step / veh.circumradius
        self.prims = _Primitives(opt)
        self.grid = StateGrid(scene, opt.xy_resolution, opt.heading_bins)
        self.holo = HolonomicHeuristic(scene, scene.goal, opt.xy_resolution)
        self.start_clear, self.goal_clear = start_clear, goal_clear
        self.r_goal = min(opt.safety_margin, goal_clear)
        self.root_slack = start_clear - min(opt.safety_margin, start_clear)
        self.nodes: list[tuple] = []  # (pose, g, parent, motion, slack, h_shot, h_hol, gear)

    def shot_words(self, pose) -> list[tuple[float, list[Motion]]]:
        """Rotate-straight-rotate words to the goal (forward, reverse) with their costs, cheaper first."""
        opt, goal = self.opt, self.goal
        dx, dy = goal[0] - pose[0], goal[1] - pose[1]
        d = math.hypot(dx, dy)
        if d < 1e-9:
            r = _wrap(goal[2] - pose[2])
            return [(opt.rotation_weight * abs(r), [Motion(0, rotation=r)] if abs(r) > 1e-12 else [])]
        words = []
        for direction, offset, factor in ((1, 0.0, 1.0), (-1, math.pi, opt.reverse_penalty)):
            phi = math.atan2(dy, dx) + offset
            r1, r2 = _wrap(phi - pose[2]), _wrap(goal[2] - phi)
            word = [Motion(0, rotation=r1)] if abs(r1) > 1e-12 else []
            word.append(Motion(direction, 0.0, d))
            if abs(r2) > 1e-12:
                word.append(Motion(0, rotation=r2))
            words.append((d * factor + opt.rotation_weight * (abs(r1) + abs(r2)), word))
        return sorted(words, key=lambda w: w[0])

    def h_shot(self, pose) -> float:
        return self.shot_words(pose)[0][0]

    def chain_ok(self, pose, slack: float, motions: Sequence[Motion]) -> bool:
        """Sweep rule along ``motions`` from ``pose``; the last sample is the goal."""
        opt, checker = self.opt, self.checker
        samples, _ = sample_motions(pose, motions, opt.collision_step, self.step_rad)
        idx = checker.in_box(*samples[:, :2].min(axis=0), *samples[:, :2].max(axis=0))
        here = np.asarray(pose, dtype=float)
        for i, m in enumerate(motions):
            last = i == len(motions) - 1
            end = (self.goal_clear, self.r_goal) if last else None
            if m.direction == 0:
                ok, slack = rotation_ok(checker, idx, here, m.rotation, slack, opt.safety_margin, self.step_rad, end)
                if not ok:
                    return False
            else:
                n = _count(m, opt.collision_step, self.step_rad)
                poses = motion_poses(here, m, np.arange(1, n + 1) / n)
                lb = checker.lower_bounds(poses, idx)
                r = np.full(n, opt.safety_margin)
                if last:
                    lb[-1], r[-1] = max(lb[-1], self.goal_clear), self.r_goal
                sl = lb - r
                if not motions_ok(checker, idx, here, slack, poses[None], sl[None], np.array([m.direction * m.length / n]),
                                  np.array([m.curvature]), opt.safety_margin)[0]:
                    return False
                slack = float(sl[-1])
            here = motion_poses(here, m, np.array([1.0]))[0]
        return True

    def shot(self, node: int) -> list[Motion] | None:
        pose, _, _, _, slack, _, h_hol, _ = self.nodes[node]
        shortest = (h_hol - SHOT_HOL_SLACK) / SHOT_HOL_FACTOR
        for _, word in self.shot_words(pose):
            length = sum(m.length for m in word)
            if length < shortest:
                continue
            if not word or self.chain_ok(pose, slack, word):
                return word
        return None

    def _push(self, heap, counter, node):
        pose, g, *_rest, h_shot, h_hol, _ = self.nodes[node]
        heapq.heappush(heap, (g + self.opt.heuristic_weight * max(h_shot, h_hol), counter, node))

    def run(self, t0: float):
        """``(status, message, motions or None, expansions)`` (budget counted from ``t0``)."""
        opt, prims, grid = self.opt, self.prims, self.grid
        start = self.scene.start.as_array()
        h_hol0 = float(self.holo(np.array([start[0]]), np.array([start[1]]))[0])
        if not math.isfinite(h_hol0):
            return "no_path", "the goal is unreachable even for the inscribed disc of the footprint " \
                              "(2-D grid search)", None, 0
        root_key = int(grid.keys(start[None, :])[0])
        self.nodes.append((start, 0.0, -1, None, self.root_slack, self.h_shot(start), h_hol0, 0))
        heap: list = []
        self._push(heap, 0, 0)
        keys_of = [root_key]
        best_g: dict[int, float] = {root_key: 0.0}
        closed: set[int] = set()
        counter, expansions, since_shot = 1, 0, opt.analytic_interval
        while heap:
            _, _, node = heapq.heappop(heap)
            pose, g0, _, _, slack0, h_shot, _, gear = self.nodes[node]
            key = keys_of[node]
            if key in closed or g0 > best_g.get(key, math.inf):
                continue
            closed.add(key)
            expansions += 1
            since_shot += 1
            if time.perf_counter() - t0 > opt.time_budget:
                return "budget_exhausted", f"time budget of {opt.time_budget} s exhausted after {expansions} " \
                                           "expansions", None, expansions
            if expansions > opt.max_expansions:
                return "budget_exhausted", f"expansion budget of {opt.max_expansions} exhausted", None, expansions - 1
            every = min(opt.analytic_interval, max(1, math.ceil(h_shot / opt.analytic_scale)))
            if since_shot >= every:
                since_shot = 0
                tail = self.shot(node)
                if tail is not None:
                    return "found", f"found after {expansions} expansions", self._motions(node) + tail, expansions
            children = []  # (pose, cost, motion, slack, gear)
            world = compose(pose, prims.rel)
            m, n = world.shape[:2]
            edges = self.checker.near(pose[0], pose[1])
            slack = self.checker.lower_bounds(world.reshape(-1, 3), edges).reshape(m, n) - opt.safety_margin
            ok = motions_ok(self.checker, edges, pose, slack0, world, slack, prims.sigma, np.array(prims.kappa),
                            opt.safety_margin)
            for j in np.flatnonzero(ok):
                mo = prims.translations[j]
                c = prims.cost[j] + (opt.gear_change_penalty if gear and mo.direction != gear else 0.0)
                children.append((world[j, -1], c, mo, float(slack[j, -1]), mo.direction))
            for mo, c in zip(prims.rotations, prims.rotation_cost):
                fine, end_slack = rotation_ok(self.checker, edges, pose, mo.rotation, slack0, opt.safety_margin,
                                              self.step_rad)
                if fine:
                    children.append((motion_poses(pose, mo, np.array([1.0]))[0], c, mo, end_slack, gear))
            if not children:
                continue
            child_poses = np.array([ch[0] for ch in children])
            keys = grid.keys(child_poses)
            hh = self.holo(child_poses[:, 0], child_poses[:, 1])
            for (cpose, c, mo, cslack, cgear), k, h_hol in zip(children, keys, hh):
                k = int(k)
                if k < 0 or not np.isfinite(h_hol) or k in closed:
                    continue
                g = g0 + c
                if best_g.get(k, math.inf) <= g:
                    continue
                best_g[k] = g
                self.nodes.append((cpose, g, node, mo, cslack, self.h_shot(cpose), float(h_hol), cgear))
                keys_of.append(k)
                self._push(heap, counter, len(self.nodes) - 1)
                counter += 1
        return "no_path", f"open list exhausted after {expansions} expansions: no path at this resolution", None, \
            expansions

    def _motions(self, node: int) -> list[Motion]:
        out = []
        while self.nodes[node][2] >= 0:
            out.append(self.nodes[node][3])
            node = self.nodes[node][2]
        return out[::-1]


def merge_motions(motions: Sequence[Motion]) -> list[Motion]:
    """Join consecutive translations of equal gear and curvature, and consecutive rotations."""
    out: list[Motion] = []
    for m in motions:
        if (m.direction and m.length <= 0.0) or (not m.direction and m.rotation == 0.0):
            continue
        q = out[-1] if out else None
        if q is not None and q.direction == m.direction == 0:
            out[-1] = Motion(0, rotation=q.rotation + m.rotation)
        elif q is not None and q.direction == m.direction and q.curvature == m.curvature:
            out[-1] = Motion(q.direction, q.curvature, q.length + m.length)
        else:
            out.append(m)
    return [m for m in out if m.direction or abs(m.rotation) > 1e-12]


def motion_gears(motions: Sequence[Motion]) -> list[int]:
    """Gear index of every motion: it grows when the translation direction changes; a rotation
    belongs to the gear of the next translation (the last one's if none follows)."""
    gears, gear, last = [], 0, 0
    for m in motions:
        if m.direction:
            if last and m.direction != last:
                gear += 1
            last = m.direction
        gears.append(gear)
    # rotations right before a gear change belong to the next gear
    for i in range(len(motions) - 1, -1, -1):
        if motions[i].direction == 0 and i + 1 < len(motions):
            gears[i] = gears[i + 1]
    return gears


def _profile(amount: float, top: float, acc: float, spacing: float):
    """Rest-to-rest trapezoid over ``amount``: rows ``(tau0, dt, rate0, accel, progress0)``."""
    top = min(top, math.sqrt(acc * amount))
    d_acc = top * top / (2.0 * acc)
    phases = [(acc, top / acc, 0.0, d_acc), (0.0, (amount - 2.0 * d_acc) / top, top, amount - 2.0 * d_acc),
              (-acc, top / acc, top, d_acc)]
    rows, progress = [], 0.0
    for a, duration, v0, dist in phases:
        if duration <= 1e-12:
            continue
        n = max(1, int(math.ceil(dist / spacing - 1e-9)))
        h = duration / n
        for k in range(n):
            tau = k * h
            rows.append((h, v0 + a * tau, a, progress + v0 * tau + 0.5 * a * tau * tau))
        progress += dist
    return rows


def time_parametrize_motions(scene: Scene, motions: Sequence[Motion], speed_limit: float | None,
                             knot_spacing: float) -> Trajectory:
    """Stop-and-go trajectory of ``motions`` in the model's columns (module docstring)."""
    veh = scene.vehicle
    vmax = veh.max_speed if speed_limit is None else min(speed_limit, veh.max_speed)
    spacing_rad = knot_spacing / veh.circumradius
    here = scene.start.as_array()
    rows: list[list[float]] = []  # t, x, y, theta, v, omega, a, yaw_accel, segment
    t = 0.0
    for m, gear in zip(motions, motion_gears(motions)):
        if m.direction == 0:
            sign = math.copysign(1.0, m.rotation)
            for dt, w, acc, done in _profile(abs(m.rotation), veh.max_yaw_rate, veh.max_yaw_accel, spacing_rad):
                rows.append([t, here[0], here[1], here[2] + sign * done, 0.0, sign * w, 0.0, sign * acc, gear])
                t += dt
            here = motion_poses(here, m, np.array([1.0]))[0]
            continue
        k = abs(m.curvature)
        top = vmax if k == 0.0 else min(vmax, veh.max_yaw_rate / k)
        acc_cap = veh.max_accel if k == 0.0 else min(veh.max_accel, veh.max_yaw_accel / k)
        prof = _profile(m.length, top, acc_cap, knot_spacing)
        s = np.array([r[3] for r in prof])
        poses = advance(here, m.direction * s, m.curvature)
        for (dt, v, acc, _), p in zip(prof, poses):
            vs, accs = m.direction * v, m.direction * acc
            rows.append([t, p[0], p[1], p[2], vs, m.curvature * vs, accs, m.curvature * accs, gear])
            t += dt
        here = motion_poses(here, m, np.array([1.0]))[0]
    if not rows:
        rows.append([t, *here, 0.0, 0.0, 0.0, 0.0, 0])
        t += STANDSTILL
    last = rows[-1]
    rows.append([t, *here, 0.0, 0.0, last[6], last[7], last[8]])
    arr = np.array(rows, dtype=float)
    names = ("t", "x", "y", "theta", "v", "omega", "a", "yaw_accel")
    cols = {name: arr[:, i] for i, name in enumerate(names)}
    return Trajectory(**cols, segment=arr[:, 8].astype(int), kinematics=model_for(veh).name)


def build_in_place_result(scene: Scene, opt: HybridAStarOptions, search: InPlaceSearch, motions: Sequence[Motion],
                          message: str, expansions: int, t0: float, search_time: float) -> HybridAStarResult:
    motions = merge_motions(motions)
    traj = time_parametrize_motions(scene, motions, opt.speed_limit, opt.knot_spacing)
    if opt.exact_check:
        bad = knot_violations(scene, traj.poses)
        if len(bad):
            k = int(bad[0])
            return HybridAStarResult(False, "trajectory_failed",
                                     f"internal error: trajectory knot {k} at {tuple(np.round(traj.poses[k], 3))} "
                                     f"is in collision ({len(bad)} knots); please report", expansions=expansions,
                                     time=time.perf_counter() - t0, search_time=search_time)
    path, owner = sample_motions(scene.start.as_array(), motions, opt.collision_step, search.step_rad)
    gears = motion_gears(motions)
    gear_dir: dict[int, int] = {}
    for m, g in zip(motions, gears):
        if m.direction:
            gear_dir.setdefault(g, m.direction)
    directions = np.array([gear_dir.get(gears[i], 1) if motions else 1 for i in owner], dtype=int)
    knot_gear = np.array([gears[i] if motions else 0 for i in owner])
    change = np.flatnonzero(np.diff(knot_gear[:-1]) != 0) + 1
    bounds = [0, *change.tolist(), len(path) - 1]
    ranges = tuple((bounds[i], bounds[i + 1]) for i in range(len(bounds) - 1))
    pieces = tuple(Piece(m.direction, 0.0, m.length, m.curvature) for m in motions if m.direction)
    rotation = float(sum(abs(m.rotation) for m in motions))
    return HybridAStarResult(True, "found", f"{message}; {len(motions)} motion(s), "
                             f"{math.degrees(rotation):.0f} deg rotated in place", path=path, directions=directions,
                             steering=np.zeros(len(path)), gear_segments=ranges, trajectory=traj, pieces=pieces,
                             expansions=expansions, time=time.perf_counter() - t0, search_time=search_time,
                             transition="stop", in_place_rotation=rotation)
