"""Staging-pose candidates: where a segment may end.

Three sources, all cheap geometry on the scene (the fourth, Reeds-Shepp cusps, is
:mod:`.bridges`):

* **goal side** (pre-goal poses): the vehicle model driven *out of the goal* (time reversal). For a
  final reverse entry the car drives forward out of the goal along a straight then an arc of the
  bicycle model (``rollout_straights`` x ``rollout_curvatures`` x both turning directions), until
  its footprint would come within ``swing_margin`` of the environment (then ``BACKOFF`` back),
  the heading change reaches ``rollout_max_turn`` or the length ``rollout_max_length``; the
  poses along it (every ``rollout_keep_every`` of heading change, and the last) reach the goal in
  one gear by construction. Where the goal is confined (a parallel slot, a dead end) these stay
  short, so a back-and-forth tree continues (``swing_depth`` levels, ``swing_beam`` poses per
  level; "drive until blocked" moves in the other gear straight or at the curvatures of the OCP's
  Dubins radii, and in the same gear straight or at full lock): the unparking maneuver, read
  backwards. The beam of a level: the poses closest to the other end of the task (``rank``),
  the most open ones, and the rest spread out.
* **start side**: the same out of the start (``start_depth`` levels), ranked towards the goal.
* **open area** (reorientation poses): footprint centres on a ``open_spacing`` grid where the
  free-space distance field is large, ``open_headings`` headings each (plus the start and goal
  headings), kept when the footprint clearance is at least ``anchor_margin``, most open first and
  spread out (``open_max``). This is where major heading changes belong.

Every candidate keeps an approximate footprint clearance (the ranking's rho) and a short
description used in rationales. Nothing here connects candidates; see :mod:`.planner`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from parkmind.deadline import current_deadline
from parkmind.decision.geometric.options import GeometricOptions
from parkmind.decision.geometric.reach import FreeSpace
from parkmind.scene.pose import wrap_angle
from parkmind.scene.scene import Scene

BACKOFF = 0.40  # [m] a "drive until blocked" pose is taken this far before the blocking point
SWING_BACKOFF = 0.25  # [-] back-and-forth moves back off this fraction of their length (at most BACKOFF)
SPREAD = 0.75  # [m] beam poses of a back-and-forth level are at least this far apart (position + heading)
HEADING_WEIGHT = 2.0  # [m/rad] heading part of the pose distance used to spread the beam
SWING_MIN_HALF = 1.0  # [m] a back-and-forth move also offers its halfway pose when that is this far out
DEDUP_POSITION = 0.30  # [m] candidates closer than this ...
DEDUP_HEADING = math.radians(8.0)  # [rad] ... and with headings closer than this are merged
TIGHT_DEDUP = 0.5  # [-] ... (this fraction of both, where one is a stop close to an obstacle: in a tight
# slot a few degrees of heading at the end of a move decide whether the next move fits)
OPEN_DEDUP_POSITION = 1.0  # [m] open-area poses: spread at least this far apart ...
OPEN_DEDUP_HEADING = math.radians(25.0)  # [rad] ... or differ by this much in heading


@dataclass(frozen=True)
class Candidate:
    """A staging-pose candidate (local frame)."""

    pose: tuple[float, float, float]  # (x [m], y [m], theta [rad])
    source: str  # "goal", "start", "open", "shifted"
    clearance: float  # [m] approximate footprint clearance (SDF)
    openness: float  # [m] free-space distance at the footprint centre
    depth: int = 0  # rollout moves from the root (0 for open-area poses)
    root_gear: int = 0  # gear of the first move out of the root (as driven out of the root)
    note: str = ""  # how it was made, in words
    gear: int = 0  # gear of the last move that made it (as driven out of the root)
    travel: float = 0.0  # [m] rough cost of reaching it from the root (lengths + gear changes)
    tight: bool = False  # a "drive until blocked" stop taken only ``tight_stop`` before the blocking point

    @property
    def array(self) -> np.ndarray:
        return np.asarray(self.pose, dtype=float)


def arc_poses(pose, direction: int, kappa: float, length: float, step: float) -> np.ndarray:
    """Exact rear-axle poses ``(M, 3)`` along a constant-curvature move of ``length`` [m] in
    ``direction`` (+1/-1), curvature ``kappa`` [1/m] (per metre of *forward* travel), sampled at
    most ``step`` apart, the start pose included."""
    x, y, th = (float(v) for v in pose)
    n = max(1, int(math.ceil(length / step)))
    s = direction * length * np.arange(0, n + 1) / n
    out = np.empty((n + 1, 3))  # filled column by column: column_stack costs more than the arithmetic here
    if abs(kappa) < 1e-12:
        out[:, 0] = x + s * math.cos(th)
        out[:, 1] = y + s * math.sin(th)
        out[:, 2] = th
        return out
    ths = th + kappa * s
    out[:, 0] = x + (np.sin(ths) - math.sin(th)) / kappa
    out[:, 1] = y - (np.cos(ths) - math.cos(th)) / kappa
    out[:, 2] = ths
    return out


def _free_prefix(free: FreeSpace, poses: np.ndarray, margin: float, relief: float) -> int:
    """Number of leading poses that pass the margin test (the first ``relief`` metres only need
    C_free: the root itself may be tight)."""
    hit = np.flatnonzero(free.surely_hit(poses))
    if len(hit):  # nothing beyond a certain collision matters
        poses = poses[: int(hit[0])]
        if len(poses) == 0:
            return 0
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
    ok = np.empty(len(poses), dtype=bool)
    near = s <= relief
    if np.any(near):
        ok[near] = free.free(poses[near], 0.0)
    if np.any(~near):
        ok[~near] = free.free(poses[~near], margin)
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if len(bad) else len(poses)


class CandidateBuilder:
    """Builds the candidate set of one scene (see the module docstring)."""

    def __init__(self, scene: Scene, free: FreeSpace, options: GeometricOptions):
        self.scene = scene
        self.free = free
        self.o = options
        self.kmax = scene.vehicle.max_curvature

    # -- rollouts ----------------------------------------------------------------------------------
    def _rollout(self, root: np.ndarray, direction: int, straight: float, kappa: float, relief: float):
        """Poses kept along one straight-then-arc rollout, each with its description."""
        o = self.o
        out = []
        if straight > 0.0:
            line = arc_poses(root, direction, 0.0, straight, o.rollout_step)
            n = _free_prefix(self.free, line, o.swing_margin, relief)
            if n < len(line):
                return out  # the straight itself is blocked; a shorter straight covers this
            base = line[-1]
        else:
            base = root
        if kappa == 0.0:
            length = o.rollout_max_length - straight
            turn_len = length
        else:
            turn_len = min(o.rollout_max_length - straight, o.rollout_max_turn / abs(kappa))
        if turn_len <= o.rollout_step:
            return out
        full = arc_poses(base, direction, kappa, turn_len, o.rollout_step)
        n = _free_prefix(self.free, full, o.swing_margin, max(relief - straight, 0.0))
        if n <= 1:
            return out
        arc = full[:n]
        s = np.arange(n) * (turn_len / (len(full) - 1))  # [m] travelled along the arc
        if kappa == 0.0:
            keep = [i for i in range(1, n) if s[i] >= 1.0 and abs(s[i] - round(s[i])) < 0.5 * o.rollout_step]
        else:
            dth = np.abs(arc[:, 2] - arc[0, 2])
            marks = np.arange(o.rollout_keep_every, dth[-1] + 1e-9, o.rollout_keep_every)
            keep = sorted({int(i) for i in np.searchsorted(dth, marks) if i < n})
        tight = None
        if n < len(full):  # blocked: keep the pose BACKOFF before the blocking point
            back = int(round(BACKOFF / o.rollout_step))
            if n - 1 - back > 0:
                keep.append(n - 1 - back)
            keep = [i for i in keep if i <= n - 1 - back]
            if o.tight_stop > 0.0:  # and the one close to it
                tight = n - 1 - int(round(o.tight_stop / o.rollout_step))
                if tight > max(n - 1 - back, 0):
                    keep.append(tight)
        else:
            keep.append(n - 1)
        side = "left" if kappa * direction > 0 else "right"
        for i in sorted(set(keep)):
            if i <= 0:
                continue
            turn = math.degrees(abs(arc[i, 2] - arc[0, 2]))
            gear = "forward" if direction > 0 else "reverse"
            if kappa == 0.0:
                note = f"{gear} {straight + s[i]:.1f} m straight"
            else:
                lock = "full lock" if abs(kappa) >= 0.99 * self.kmax else f"{abs(kappa) / self.kmax:.0%} lock"
                note = (f"{gear} {straight:.1f} m straight, then {turn:.0f} deg {side} at {lock}" if straight > 0
                        else f"{gear} {turn:.0f} deg {side} at {lock}")
            out.append((arc[i].copy(), note + (", close to the obstacle" if i == tight else ""), i == tight))
        return out

    def _swing(self, root: np.ndarray, direction: int, kappa: float, relief: float):
        """One "drive until blocked" move (full/partial lock or straight) for the back-and-forth
        tree: the pose shortly before the blocking point and the one halfway, with descriptions."""
        o = self.o
        length = o.rollout_max_length if kappa == 0.0 else min(o.rollout_max_length, o.rollout_max_turn / abs(kappa))
        arc = arc_poses(root, direction, kappa, length, o.swing_step)
        n = _free_prefix(self.free, arc, o.swing_margin, relief)
        travelled = (n - 1) * length / (len(arc) - 1)
        back = int(round(min(BACKOFF, SWING_BACKOFF * travelled) / o.swing_step)) if n < len(arc) else 0
        i = n - 1 - back
        if i <= 0:
            return []
        gear = "forward" if direction > 0 else "reverse"
        side = "straight" if kappa == 0.0 else ("left" if kappa * direction > 0 else "right")
        step = length / (len(arc) - 1)
        out = [(arc[i].copy(), f"{gear} {i * step:.1f} m {side}", i * step, False)]
        if n < len(arc) and o.tight_stop > 0.0:  # also the stop close to the blocking point
            j = n - 1 - int(round(o.tight_stop / o.swing_step))
            if (j - i) * step >= 0.5 * o.tight_stop:
                out.append((arc[j].copy(), f"{gear} {j * step:.1f} m {side}, close to the obstacle", j * step, True))
        half = i // 2
        if half * step >= SWING_MIN_HALF and abs(kappa) >= 0.99 * self.kmax:
            out.append((arc[half].copy(), f"{gear} {half * step:.1f} m {side}", half * step, False))
        return out

    def tree(self, root, source: str, gears=(1, -1), depth: int = 1, rank=None) -> list[Candidate]:
        """Rollouts out of ``root`` in ``gears`` (first move), then ``depth - 1`` back-and-forth
        levels (alternating gears) from the ``swing_beam`` best poses of the previous level:
        lowest ``rank(poses (N, 3)) -> (N,)`` (e.g. a lower bound of the cost to the other end of
        the task), else the most open."""
        o = self.o
        root = np.asarray(root, dtype=float)
        relief = 1.0  # [m] the root may be tight: near it only C_free is required
        out: list[Candidate] = []
        kappas = [0.0] + [sgn * f * self.kmax for f in o.rollout_curvatures for sgn in (1.0, -1.0)]
        for gear in gears:
            for straight in o.rollout_straights:
                for kappa in kappas:
                    if kappa == 0.0 and straight > 0.0:
                        continue
                    for pose, note, tight in self._rollout(root, gear, straight, kappa, relief):
                        c = self.make(pose, source, 1, gear, note, gear)
                        out.append(replace(c, travel=float(np.hypot(*(pose[:2] - root[:2]))), tight=tight))
        frontier = list(out)
        # curvatures whose arcs are exactly the segment OCP's Dubins guesses (radius factors x R_min)
        swing_kappas = [0.0] + [sgn * self.kmax / f for f in o.radius_factors[:2] for sgn in (1.0, -1.0)]
        for level in range(2, depth + 1):
            current_deadline().check("the geometric decider's staging-pose trees")
            if not frontier:
                break
            # the beam: the poses closest to the other end of the task (``rank``, greedy) for a
            # third, the most open for another, and the rest spread out as far as possible from
            # those (farthest-point sampling in position and heading: coverage of what the
            # back-and-forth moves can reach)
            frontier = _beam(frontier, o.swing_beam, rank)
            nxt: list[Candidate] = []
            for c in frontier:
                # the other gear (a swing of a back-and-forth maneuver) with every curvature; the
                # same gear (a stop, then on: S-curves and corridor turns) straight or at full lock
                moves = [(-c.gear, k) for k in swing_kappas] + [(c.gear, k) for k in swing_kappas[:3]]
                for gear, kappa in moves:
                    for pose, note, length, tight in self._swing(c.array, gear, kappa, 0.0):
                        child = self.make(pose, source, level, c.root_gear, f"{c.note}; {note}", gear)
                        cost = length + (o.gear_change_cost if gear != c.gear else o.segment_cost)
                        nxt.append(replace(child, travel=c.travel + cost, tight=tight))
            out.extend(nxt)
            frontier = nxt
        return [c for c in out if c.clearance >= (o.anchor_margin if c.depth == 1 and not c.tight else o.swing_margin)]

    def make(self, pose, source: str, depth: int = 0, root_gear: int = 0, note: str = "", gear: int = 0) -> Candidate:
        """A candidate at ``pose`` with its clearance and openness measured."""
        clear = float(self.free.clearance(pose[None])[0])
        center = pose[:2] + self.scene.vehicle.center_offset * np.array([math.cos(pose[2]), math.sin(pose[2])])
        openness = float(self.free.openness(center))
        return Candidate((float(pose[0]), float(pose[1]), float(wrap_angle(pose[2]))), source, clear, openness,
                         depth, root_gear, note, gear)

    # -- open area -----------------------------------------------------------------------------------
    def open_area(self) -> list[Candidate]:
        """Reorientation poses in the most open part of the free space (see the module docstring)."""
        o = self.o
        veh = self.scene.vehicle
        x0, y0, x1, y1 = self.scene.bounds
        xs = np.arange(x0 + 0.5 * o.open_spacing, x1, o.open_spacing)
        ys = np.arange(y0 + 0.5 * o.open_spacing, y1, o.open_spacing)
        gx, gy = np.meshgrid(xs, ys)
        centers = np.column_stack([gx.ravel(), gy.ravel()])
        if len(centers) == 0:
            return []
        centers = centers[self.free.openness(centers) >= veh.half_width + o.anchor_margin]
        heads = list(np.linspace(-math.pi, math.pi, o.open_headings, endpoint=False))
        for th in (self.scene.start.theta, self.scene.goal.theta):
            heads += [wrap_angle(th), wrap_angle(th + math.pi)]
        heads = np.array(heads)
        if len(centers) == 0:
            return []
        cc = np.repeat(centers, len(heads), axis=0)
        hh = np.tile(heads, len(centers))
        poses = np.column_stack([cc[:, 0] - veh.center_offset * np.cos(hh), cc[:, 1] - veh.center_offset * np.sin(hh), hh])
        ok = self.free.free(poses, o.anchor_margin)
        poses, cc = poses[ok], cc[ok]
        if len(poses) == 0:
            return []
        clear = self.free.clearance(poses)
        openness = self.free.openness(cc)
        order = np.lexsort((np.arange(len(poses)), -np.round(clear, 2)))
        kept: list[int] = []
        kp = np.empty((0, 3))
        for i in order:
            if len(kept) >= o.open_max:
                break
            if len(kept):
                dpos = np.hypot(kp[:, 0] - poses[i, 0], kp[:, 1] - poses[i, 1])
                dth = np.abs(wrap_angle(kp[:, 2] - poses[i, 2]))
                if np.any((dpos < OPEN_DEDUP_POSITION) & (dth < OPEN_DEDUP_HEADING)):
                    continue
            kept.append(int(i))
            kp = np.vstack([kp, poses[i]])
        return [Candidate(tuple(float(v) for v in poses[i]), "open", float(clear[i]), float(openness[i]), 0, 0,
                          f"open area, {openness[i]:.1f} m from the nearest obstacle or wall") for i in kept]


def _beam(frontier: list[Candidate], count: int, rank=None) -> list[Candidate]:
    """``count`` poses of a tree level to continue from (see :meth:`CandidateBuilder.tree`)."""
    ids = np.arange(len(frontier))
    poses = np.array([c.pose for c in frontier])
    chosen: list[int] = []

    def take(order, k):
        for i in order:
            if len(chosen) >= k:
                break
            i = int(i)
            if i not in chosen and all(_pose_distance(poses[i], poses[j]) >= SPREAD for j in chosen):
                chosen.append(i)

    third = max(1, count // 3)
    if rank is not None:  # one score per pose, or one row of scores per ranking (taken in turn)
        scores = np.atleast_2d(np.asarray(rank(poses), dtype=float))
        orders = [iter(np.lexsort((ids, np.round(row, 3)))) for row in scores]
        while len(chosen) < min(third, len(frontier)) and orders:
            for it in list(orders):
                before = len(chosen)
                for i in it:
                    take([i], len(chosen) + 1)
                    if len(chosen) > before:
                        break
                else:
                    orders.remove(it)
                if len(chosen) >= third:
                    break
    take(np.lexsort((ids, -np.round([c.openness for c in frontier], 3))), min(count, len(chosen) + third))
    while len(chosen) < min(count, len(frontier)):
        dist = np.array([min((_pose_distance(poses[i], poses[j]) for j in chosen), default=np.inf) for i in ids])
        dist[chosen] = -1.0
        best = int(np.argmax(dist))
        if dist[best] < SPREAD:
            break
        chosen.append(best)
    return [frontier[i] for i in chosen]


def _pose_distance(p: np.ndarray, q: np.ndarray) -> float:
    """Distance [m] between poses: position, plus ``HEADING_WEIGHT`` m per radian of heading."""
    return float(math.hypot(p[0] - q[0], p[1] - q[1]) + HEADING_WEIGHT * abs(wrap_angle(p[2] - q[2])))


def deduplicate(cands: list[Candidate]) -> list[Candidate]:
    """Drop candidates within :data:`DEDUP_POSITION` and :data:`DEDUP_HEADING` of an earlier one
    (:data:`TIGHT_DEDUP` times those where either is a ``tight`` stop)."""
    out: list[Candidate] = []
    if not cands:
        return out
    arr = np.array([c.pose for c in cands])
    tight = np.array([c.tight for c in cands])
    taken = np.zeros(len(cands), dtype=bool)
    for i, c in enumerate(cands):
        if taken[i]:
            continue
        out.append(c)
        d = np.hypot(arr[:, 0] - arr[i, 0], arr[:, 1] - arr[i, 1])
        h = np.abs(wrap_angle(arr[:, 2] - arr[i, 2]))
        scale = np.where(tight | c.tight, TIGHT_DEDUP, 1.0)  # stops close to an obstacle: finer
        taken |= (d < scale * DEDUP_POSITION) & (h < scale * DEDUP_HEADING)
    return out
