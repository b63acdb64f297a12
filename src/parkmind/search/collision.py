"""Vectorised, conservative footprint clearance for the search: rectangle-vs-segment separating axes.

Every boundary edge of the environment (the rings of all obstacles and of the workspace W) is a
segment. For a pose p and a segment e the separating-axis gaps along the footprint's two axes and
the segment's normal are computed in numpy for all (pose, segment) pairs at once;

    lb(p) = min over segments e of  max(gap_u, gap_v, gap_n)       (capped at ``cap``)

is a **lower bound** of the Euclidean distance between the solid footprint F(p) and the boundary
of W \\ O (for convex sets the projection gap on any unit axis is at most their distance), and
``lb <= 0`` iff F(p) meets some edge (these three axes are complete for a rectangle and a segment).
The gap alone can be up to a factor sqrt(2) low (corner-to-corner), so for free poses every pair
whose gap lies in (0, cap) gets its exact rectangle-segment distance instead: below ``cap``, ``lb``
is then the exact clearance (never optimistic in any case).

Why edges suffice: the search only moves continuously from the start pose, which is checked to
lie in C_free exactly (shapely). A continuous motion cannot enter an obstacle or leave W without
its footprint meeting an edge first, so "no sample meets an edge, with enough clearance to cover
the motion between samples" (see :func:`motions_ok`) proves the whole sweep collision-free.

Sweep rule (:func:`motions_ok`): between two consecutive samples a and b no footprint point moves
more than ``T = ds * (1 + R_c |kappa|)`` (ds the reference-point travel, R_c the circumradius about
the reference point). With required clearances r_a, r_b and slacks ``s = lb - r``, the footprint
at every intermediate time keeps a clearance >= min(r_a, r_b) if ``s_a >= 0``, ``s_b >= 0`` and
``s_a + s_b >= T`` (at time tau a point is within t_a of its place at a and within T - t_a of its
place at b; one of the two is below the slack). A step that fails only the last condition is
split into 4 sub-steps whose new samples are checked the same way, up to 3 times
(:meth:`SegmentChecker.steps_ok`), so tight passages are verified almost exactly.

Only segments within ``reach`` of a query point matter (clearances beyond ``cap`` are clipped), so
segments are pre-bucketed on a coarse grid (:meth:`SegmentChecker.near`).
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Polygon

from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import VehicleParams
from parkmind.search.pieces import advance

CLEARANCE_CAP = 1.0  # [m] default clip of the clearances (the planner uses what its sweep rule needs)
BUCKET_SIZE = 1.0  # [m] side of the coarse cells that pre-select nearby segments
BUCKET_CHUNK = 4096  # [-] buckets per vectorised distance computation (memory)
REFINE_LEVELS = 3  # [-] recursive refinements of a step that fails the sweep rule
REFINE_SPLIT = 4  # [-] sub-steps per refinement (finest step = step / 4**3)


def _ring_segments(poly: Polygon) -> list[np.ndarray]:
    rings = [poly.exterior, *poly.interiors]
    out = []
    for ring in rings:
        c = np.asarray(ring.coords, dtype=float)
        out.append(np.column_stack([c[:-1], c[1:]]))  # (n, 4): ax, ay, bx, by
    return out


def scene_segments(scene: Scene) -> np.ndarray:
    """All boundary edges of W and of the obstacles, ``(E, 4)`` rows ``(ax, ay, bx, by)`` [m]."""
    parts = _ring_segments(scene.workspace)
    for obstacle in scene.obstacles:
        parts += _ring_segments(obstacle)
    seg = np.concatenate(parts, axis=0)
    keep = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]) > 1e-12
    return seg[keep]


def point_segment_distance(px, py, seg: np.ndarray) -> np.ndarray:
    """Distances ``(P, E)`` [m] from points ``(P,)`` to segments ``(E, 4)``."""
    px = np.asarray(px, dtype=float)[:, None]
    py = np.asarray(py, dtype=float)[:, None]
    ax, ay, bx, by = seg[:, 0], seg[:, 1], seg[:, 2], seg[:, 3]
    dx, dy = bx - ax, by - ay
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
    return np.hypot(px - ax - t * dx, py - ay - t * dy)


class SegmentChecker:
    """Clearance lower bounds of the vehicle footprint against the scene's edges (module docstring).

    ``reach`` [m]: the largest distance from a query point (an expansion's parent pose) to any
    reference point of the poses tested with :meth:`near` (e.g. the primitive length).
    """

    def __init__(self, scene: Scene, *, reach: float = 0.0, cap: float = CLEARANCE_CAP,
                 bucket: float = BUCKET_SIZE):
        veh: VehicleParams = scene.vehicle
        self.vehicle = veh
        self.cap = float(cap)
        self.seg = scene_segments(scene)
        ax, ay, bx, by = self.seg.T
        length = np.hypot(bx - ax, by - ay)
        self.nx = -(by - ay) / length  # unit normal of every segment
        self.ny = (bx - ax) / length
        self.n_dot_a = self.nx * ax + self.ny * ay
        self.x_min, self.x_max = -veh.rear_overhang, veh.length - veh.rear_overhang  # body frame
        self.half_len = 0.5 * veh.length
        self.center_offset = veh.center_offset
        self.half_width = veh.half_width
        self.circumradius = veh.circumradius
        # coarse buckets of nearby segments
        minx, miny, maxx, maxy = scene.workspace.bounds
        self.bucket = float(bucket)
        self.origin = np.array([minx - reach, miny - reach])
        self.nbx = int(math.ceil((maxx - minx + 2 * reach) / bucket)) + 1
        self.nby = int(math.ceil((maxy - miny + 2 * reach) / bucket)) + 1
        radius = self.circumradius + reach + self.cap + bucket / math.sqrt(2.0)
        cx = self.origin[0] + bucket * (np.arange(self.nbx) + 0.5)
        cy = self.origin[1] + bucket * (np.arange(self.nby) + 0.5)
        gx, gy = np.meshgrid(cx, cy, indexing="ij")
        gx, gy = gx.ravel(), gy.ravel()
        self._buckets: list[np.ndarray] = []
        for i in range(0, len(gx), BUCKET_CHUNK):  # bounded memory for large scenes
            close = point_segment_distance(gx[i : i + BUCKET_CHUNK], gy[i : i + BUCKET_CHUNK], self.seg) <= radius
            self._buckets += [np.flatnonzero(row) for row in close]
        self._all = np.arange(len(self.seg))

    # -- segment selection ----------------------------------------------------------------------
    def near(self, x: float, y: float) -> np.ndarray:
        """Indices of the segments that can matter for poses within ``reach`` of ``(x, y)``."""
        i = int((x - self.origin[0]) // self.bucket)
        j = int((y - self.origin[1]) // self.bucket)
        if 0 <= i < self.nbx and 0 <= j < self.nby:
            return self._buckets[i * self.nby + j]
        return self._all

    def in_box(self, minx: float, miny: float, maxx: float, maxy: float) -> np.ndarray:
        """Indices of the segments that can matter for reference points in the box."""
        pad = self.circumradius + self.cap
        s = self.seg
        lo_x, hi_x = np.minimum(s[:, 0], s[:, 2]), np.maximum(s[:, 0], s[:, 2])
        lo_y, hi_y = np.minimum(s[:, 1], s[:, 3]), np.maximum(s[:, 1], s[:, 3])
        keep = (hi_x >= minx - pad) & (lo_x <= maxx + pad) & (hi_y >= miny - pad) & (lo_y <= maxy + pad)
        return np.flatnonzero(keep)

    # -- clearance -------------------------------------------------------------------------------
    def lower_bounds(self, poses: np.ndarray, idx: np.ndarray | None = None) -> np.ndarray:
        """Clearance lower bounds ``(P,)`` [m] of poses ``(P, 3)`` against segments ``idx``
        (all if None), clipped to ``cap``; ``<= 0`` means the footprint meets an edge.

        Pairs whose separating-axis gap is positive but below ``cap`` get their exact
        rectangle-segment distance (the smaller of the endpoint-to-rectangle and
        corner-to-segment distances, which is exact for disjoint convex sets)."""
        p = np.asarray(poses, dtype=float)
        if idx is None:
            idx = self._all
        if len(idx) == 0 or len(p) == 0:
            return np.full(len(p), self.cap)
        s = self.seg[idx]
        c = np.cos(p[:, 2])[:, None]
        sn = np.sin(p[:, 2])[:, None]
        px, py = p[:, 0:1], p[:, 1:2]
        ax, ay = s[:, 0] - px, s[:, 1] - py  # (P, E), relative to the reference point
        bx, by = s[:, 2] - px, s[:, 3] - py
        # body-frame endpoints: u along the heading, v to the left
        au, bu = ax * c + ay * sn, bx * c + by * sn
        av, bv = ay * c - ax * sn, by * c - bx * sn
        hw = self.half_width
        gap = np.maximum(self.x_min - np.maximum(au, bu), np.minimum(au, bu) - self.x_max)
        np.maximum(gap, np.maximum(-hw - np.maximum(av, bv), np.minimum(av, bv) - hw), out=gap)
        # segment normal n: the segment projects to one value, the rectangle to centre +- extent
        nx, ny = self.nx[idx], self.ny[idx]
        nu = nx * c + ny * sn  # n . u
        nv = ny * c - nx * sn  # n . v
        seg_proj = self.n_dot_a[idx] - (nx * px + ny * py)  # n . (a - p)
        gap_n = np.abs(seg_proj - self.center_offset * nu) - (self.half_len * np.abs(nu) + hw * np.abs(nv))
        np.maximum(gap, gap_n, out=gap)
        # exact distances only where they can change the result: free poses, gaps below the clip
        near = (gap > 0.0) & (gap < self.cap) & (gap.min(axis=1) > 0.0)[:, None]
        if np.any(near):
            gap[near] = self._exact(au[near], av[near], bu[near], bv[near])
        return np.minimum(gap.min(axis=1), self.cap)

    def _exact(self, au, av, bu, bv) -> np.ndarray:
        """Distance between the body-frame rectangle and disjoint segments (flat arrays)."""
        x0, x1, hw = self.x_min, self.x_max, self.half_width

        def to_rect(u, v):
            du = np.maximum(np.maximum(x0 - u, u - x1), 0.0)
            dv = np.maximum(np.abs(v) - hw, 0.0)
            return du * du + dv * dv

        d2 = np.minimum(to_rect(au, av), to_rect(bu, bv))
        eu, ev = bu - au, bv - av
        inv = 1.0 / (eu * eu + ev * ev)
        for cu, cv in ((x0, -hw), (x1, -hw), (x1, hw), (x0, hw)):
            wu, wv = cu - au, cv - av
            t = np.minimum(np.maximum((wu * eu + wv * ev) * inv, 0.0), 1.0)
            wu -= t * eu
            wv -= t * ev
            np.minimum(d2, wu * wu + wv * wv, out=d2)
        return np.sqrt(d2)

    def travel_bound(self, step, curvature):
        """Largest travel [m] of any footprint point while the reference point moves ``step`` [m]
        on a path of ``curvature`` [1/m] (scalars or arrays)."""
        return np.abs(step) * (1.0 + self.circumradius * np.abs(curvature))

    def steps_ok(self, edges, pose_a, sigma, kappa, slack_a, slack_b, margin: float,
                 levels: int = REFINE_LEVELS, split: int = REFINE_SPLIT) -> np.ndarray:
        """Sweep rule for steps ``(S,)``: from ``pose_a (S, 3)`` a signed travel ``sigma`` at
        constant ``kappa``, end slacks ``slack_a``/``slack_b`` (both >= 0). A step failing
        ``slack_a + slack_b >= T`` is split into ``split`` sub-steps (new samples checked against
        ``edges`` with required clearance ``margin``), recursively ``levels`` times; a step is
        accepted iff it or all its sub-steps pass."""
        pose_a = np.asarray(pose_a, dtype=float)
        sigma, kappa = np.asarray(sigma, dtype=float), np.asarray(kappa, dtype=float)
        slack_a, slack_b = np.asarray(slack_a, dtype=float), np.asarray(slack_b, dtype=float)
        failed = np.zeros(len(sigma), dtype=bool)
        need = slack_a + slack_b < self.travel_bound(sigma, kappa)
        owner = np.flatnonzero(need)
        pa, sg, kp, sa, sb = pose_a[need], sigma[need], kappa[need], slack_a[need], slack_b[need]
        frac = np.arange(1, split) / split
        for _ in range(levels):
            if len(owner) == 0:
                return ~failed
            sub = advance(pa[:, None, :], sg[:, None] * frac, kp[:, None])  # (I, split-1, 3)
            lb = self.lower_bounds(sub.reshape(-1, 3), edges).reshape(len(owner), split - 1)
            chain = np.concatenate([sa[:, None], lb - margin, sb[:, None]], axis=1)
            bad_point = np.any(chain[:, 1:-1] < 0.0, axis=1)
            failed[owner[bad_point]] = True
            t_sub = self.travel_bound(sg / split, kp)
            pair_bad = (chain[:, :-1] + chain[:, 1:] < t_sub[:, None]) & ~bad_point[:, None]
            ii, jj = np.nonzero(pair_bad)
            starts = np.concatenate([pa[:, None, :], sub], axis=1)
            pa, sg, kp = starts[ii, jj], sg[ii] / split, kp[ii]
            sa, sb, owner = chain[ii, jj], chain[ii, jj + 1], owner[ii]
            live = ~failed[owner]
            pa, sg, kp, sa, sb, owner = pa[live], sg[live], kp[live], sa[live], sb[live], owner[live]
        failed[owner] = True  # still unresolved at the finest level
        return ~failed


def motions_ok(checker: SegmentChecker, edges, start: np.ndarray, slack_start, samples: np.ndarray,
               slack: np.ndarray, sigma: np.ndarray, kappa: np.ndarray, margin: float) -> np.ndarray:
    """Sweep rule for ``M`` motions from poses ``start (M, 3)`` (or one ``(3,)``) with slack
    ``slack_start`` (scalar or ``(M,)``) through ``samples (M, n, 3)`` with slacks ``slack (M, n)``;
    step j (sample j-1, or the start, to sample j) has signed travel ``sigma`` and curvature
    ``kappa``, each ``(M,)`` or ``(M, n)``. Returns ``(M,)`` booleans (see the module docstring)."""
    m, n = slack.shape
    slack_start = np.broadcast_to(np.asarray(slack_start, dtype=float), (m,))
    prev = np.empty_like(slack)
    prev[:, 0] = slack_start
    prev[:, 1:] = slack[:, :-1]
    ok = np.all(slack >= 0.0, axis=1) & (slack_start >= 0.0)
    sig = np.broadcast_to(np.asarray(sigma, dtype=float).reshape(m, -1), (m, n))
    kap = np.broadcast_to(np.asarray(kappa, dtype=float).reshape(m, -1), (m, n))
    short = (prev + slack < checker.travel_bound(sig, kap)) & ok[:, None]
    if not short.any():
        return ok
    ii, jj = np.nonzero(short)
    start = np.broadcast_to(np.asarray(start, dtype=float), (m, 3))
    pose_a = np.where((jj == 0)[:, None], start[ii], samples[ii, np.maximum(jj - 1, 0)])
    step_ok = checker.steps_ok(edges, pose_a, sig[ii, jj], kap[ii, jj], prev[ii, jj], slack[ii, jj], margin)
    ok[ii[~step_ok]] = False
    return ok
