"""Single-gear reachability: can one segment drive from pose ``a`` to pose ``b`` in one gear?

The test is the segment OCP's own initial guess (:mod:`parkmind.ocp.guess`): the shortest Dubins
path (``ompl.base.DubinsStateSpace``) from ``a`` to ``b`` for forward travel, and the forward
Dubins path from ``b`` to ``a`` traversed backwards for reverse travel, for the turning radii
``radius_factors x R_min``, and the OCP's cubic Hermite candidate (``HERMITE``; counted on only
where it curves at most ``HERMITE_CURVATURE x kappa_max``, which the OCP can straighten out).
A connection is *reachable* when one of these paths has every sampled
footprint (``sample_spacing`` apart) inside W and at least ``margin`` from every obstacle and
from the boundary (exact: shapely tests of the footprint grown by the margin), and keeps its
distance to every feedback hot spot (:class:`HotSpot`). When the OCP starts from a guess that
is collision-free with margin it converges reliably (docs/ocp.md); a colliding guess can still
be repaired, which the search prices by the colliding path length.

This is a cheap geometric test between two given poses, not a path search: nothing here
chooses where a segment goes.

Approximate clearances (ranking only) come from a signed-distance field of W \\ O sampled on the
footprint outline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import ompl.base as ob

from parkmind.decision.geometric import dubins, hermite
from parkmind.geometry.clearance import clearances
from parkmind.geometry.cspace import in_cfree_many
from parkmind.geometry.sdf import SignedDistanceField
from parkmind.ocp.guess import hermite_path
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import VehicleParams

OMPL_BOUND = 1.0e4  # [m] SE(2) position bounds handed to OMPL (the local frame lies well inside)
OUTLINE_SPACING = 0.35  # [m] between footprint-outline points sampled for approximate clearance
END_RELIEF = 1.0  # [m] of path next to an end pose tighter than the margin where only C_free is required
COVER_DISCS = 4  # [-] discs covering the footprint (fast "surely free" test)
INNER_POINTS = 4  # [-] axis points whose inscribed discs lie in the footprint (fast "surely colliding" test)
HERMITE = 0.0  # the "radius factor" that stands for the OCP's Hermite candidate
HERMITE_CURVATURE = 1.6  # [x kappa_max] a Hermite guess curving more than this is not drivable as it is
UNDRIVABLE = 5.0  # [m] overlap-equivalent of a Hermite guess too curved to drive
OCP_TRIES = 3  # [-] candidates the segment OCP tries at most (SegmentOptions.max_tries)
SCREEN_SPACING = 0.5  # [m] about this far apart are the poses of the vectorised screen (longest path)
SCREEN_MAX_SAMPLES = 60  # [-] at most this many interior poses per guess in the screen
ESTIMATE_SPACING = 0.75  # [m] about this far apart are the poses of a cheap connection estimate
COARSE_FACTOR = 4.0  # [-] the certain-collision screen samples paths this many times coarser
SDF_ERROR_CELLS = 1.6  # [cells] error bound of the distance field (parkmind.geometry.sdf: 1.54 h on the grid)


@dataclass(frozen=True)
class HotSpot:
    """A place a failed attempt says to keep away from: footprints within ``reach`` of ``point``
    must stay at least ``distance`` from it (local frame)."""

    point: tuple[float, float]  # [m]
    distance: float  # [m] required footprint-to-point distance
    obstacle: int | None = None  # the obstacle the collision was against (None: boundary)
    reach: float = 3.0  # [m] footprints farther than this from the point are not constrained
    source: str = ""  # e.g. "attempt 1, segment 2"


@dataclass(frozen=True)
class Reach:
    """Outcome of one single-gear connection test."""

    direction: int  # +1 forward, -1 reverse
    feasible: bool  # a guess the OCP would try keeps the margin and the hot spots
    factor: float  # radius factor of that guess (x R_min; HERMITE for the Hermite curve)
    length: float  # [m] its length
    clearance: float  # [m] approximate smallest footprint clearance along it
    colliding: float  # [m] path length whose footprints fail the margin test (0 if feasible)
    turn: float  # [rad] total absolute heading change along it
    intrusion: float = 0.0  # [m] deepest intrusion into a hot spot's required distance (0 if none)


def inflated_vehicle(vehicle: VehicleParams, margin: float) -> VehicleParams:
    """The footprint rectangle grown by ``margin`` [m] on every side (same reference point)."""
    if margin <= 0.0:
        return vehicle
    return replace(vehicle, length=vehicle.length + 2.0 * margin, width=vehicle.width + 2.0 * margin,
                   rear_overhang=vehicle.rear_overhang + margin, name=f"{vehicle.name}+{margin:g}m")


def point_rect_distance(vehicle: VehicleParams, poses: np.ndarray, point) -> np.ndarray:
    """Distance [m] from ``point`` (x, y) to the footprints of ``poses`` ``(N, 3)`` (0 inside)."""
    dx = point[0] - poses[:, 0]
    dy = point[1] - poses[:, 1]
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    rear, front, hw = -vehicle.rear_overhang, vehicle.length - vehicle.rear_overhang, vehicle.half_width
    ex = np.maximum(np.maximum(rear - lx, lx - front), 0.0)
    ey = np.maximum(np.abs(ly) - hw, 0.0)
    return np.hypot(ex, ey)


def outline_points(vehicle: VehicleParams, spacing: float = OUTLINE_SPACING) -> np.ndarray:
    """Points on the body-frame footprint outline, at most ``spacing`` apart, ``(K, 2)`` [m]."""
    rear, front, hw = -vehicle.rear_overhang, vehicle.length - vehicle.rear_overhang, vehicle.half_width
    corners = np.array([[rear, -hw], [front, -hw], [front, hw], [rear, hw], [rear, -hw]])
    pts = []
    for a, b in zip(corners[:-1], corners[1:]):
        n = max(1, int(math.ceil(np.hypot(*(b - a)) / spacing)))
        pts.append(a + (b - a) * (np.arange(n)[:, None] / n))
    return np.vstack(pts)


class FreeSpace:
    """Prepared free-space tests of one scene: exact margin tests, approximate clearances, hot spots.

    Fast path of :meth:`free_many` (exact up to the distance field's error bound ``sdf_error``):
    the footprint contains the discs of radius ``w/2`` around its axis points between
    ``rear + w/2`` and ``front - w/2``, so a distance below ``w/2 - sdf_error`` at one of them
    proves a collision; ``COVER_DISCS`` discs of radius ``cover_radius`` cover the footprint, so
    distances of at least ``cover_radius + margin + sdf_error`` at all their centres prove the
    margin (nearest-node lookups: the bound grows by h / sqrt(2), ``nn_error``). Only the poses
    in between get the exact shapely test."""

    def __init__(self, scene: Scene, sdf_resolution: float = 0.10):
        self.scene = scene
        self.vehicle = scene.vehicle
        self.sdf = SignedDistanceField.from_scene(scene, resolution=sdf_resolution, padding=0.5)
        self.sdf_error = SDF_ERROR_CELLS * self.sdf.resolution  # [m]
        self.outline = outline_points(scene.vehicle)
        veh = scene.vehicle
        rear, front, hw = -veh.rear_overhang, veh.length - veh.rear_overhang, veh.half_width
        piece = veh.length / COVER_DISCS
        self.cover_radius = math.hypot(0.5 * piece, hw)  # [m]
        cover = rear + piece * (np.arange(COVER_DISCS) + 0.5)
        inner = np.linspace(rear + hw, front - hw, INNER_POINTS) if front - rear > 2 * hw else np.array([0.5 * (rear + front)])
        self._axis = np.concatenate([cover, inner])
        self._n_cover = COVER_DISCS
        self._grown: dict[float, Scene] = {}
        # nearest-node lookups add up to h / sqrt(2) to the field's own error
        self.nn_error = self.sdf_error + self.sdf.resolution / math.sqrt(2.0)  # [m]
        self._hit_grid = self.sdf.values < hw - self.nn_error
        self._free_grids: dict[float, np.ndarray] = {}

    def _sdf_fast(self, pts: np.ndarray) -> np.ndarray:
        """Bilinear SDF at points ``(..., 2)``; points off the grid read as deep outside."""
        f = self.sdf
        v = f.values
        ny, nx = v.shape
        u = (pts - f.origin) / f.resolution
        j = np.floor(u[..., 0]).astype(int)
        i = np.floor(u[..., 1]).astype(int)
        inside = (j >= 0) & (j < nx - 1) & (i >= 0) & (i < ny - 1)
        j = np.minimum(np.maximum(j, 0), nx - 2)  # = np.clip, without its overhead (called thousands of times)
        i = np.minimum(np.maximum(i, 0), ny - 2)
        tx = u[..., 0] - j
        ty = u[..., 1] - i
        out = (1 - ty) * ((1 - tx) * v[i, j] + tx * v[i, j + 1]) + ty * ((1 - tx) * v[i + 1, j] + tx * v[i + 1, j + 1])
        return np.where(inside, out, -1.0e3)

    def _grid_index(self, pts: np.ndarray):
        """Nearest SDF node of points ``(..., 2)``: row, column and whether it is on the grid."""
        f = self.sdf
        ny, nx = f.values.shape
        u = (pts - f.origin) / f.resolution
        j = np.rint(u[..., 0]).astype(np.int64)
        i = np.rint(u[..., 1]).astype(np.int64)
        inside = (j >= 0) & (j < nx) & (i >= 0) & (i < ny)
        np.maximum(i, 0, out=i)
        np.minimum(i, ny - 1, out=i)
        np.maximum(j, 0, out=j)
        np.minimum(j, nx - 1, out=j)
        return i, j, inside

    def _free_grid(self, margin: float) -> np.ndarray:
        key = round(float(margin), 6)
        if key not in self._free_grids:
            self._free_grids[key] = self.sdf.values >= self.cover_radius + self.nn_error + key
        return self._free_grids[key]

    def axis_points(self, poses: np.ndarray) -> np.ndarray:
        """The fast-path test points of ``poses`` ``(N, 3)`` -> ``(N, K, 2)``."""
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        return np.stack([poses[:, None, 0] + c[:, None] * self._axis[None], poses[:, None, 1] + s[:, None] * self._axis[None]], axis=-1)

    def surely_hit(self, poses: np.ndarray) -> np.ndarray:
        """Per pose: the footprint certainly meets an obstacle or leaves W (fast path only)."""
        poses = np.atleast_2d(poses)
        f = self.sdf
        ny, nx = f.values.shape
        inner = self._axis[self._n_cover:]
        u = (poses[:, 0, None] + np.cos(poses[:, 2])[:, None] * inner[None] - f.origin[0]) / f.resolution
        v = (poses[:, 1, None] + np.sin(poses[:, 2])[:, None] * inner[None] - f.origin[1]) / f.resolution
        j = np.rint(u).astype(np.int64)
        i = np.rint(v).astype(np.int64)
        off = (j < 0) | (j >= nx) | (i < 0) | (i >= ny)
        np.maximum(j, 0, out=j)
        np.minimum(j, nx - 1, out=j)
        np.maximum(i, 0, out=i)
        np.minimum(i, ny - 1, out=i)
        return np.any(self._hit_grid[i, j] | off, axis=1)

    def free_many(self, poses: np.ndarray, margins: np.ndarray, hotspots: tuple[HotSpot, ...] = (),
                  stop_on_collision: bool = False) -> np.ndarray:
        """Per pose: footprint in W, at least ``margins[k]`` [m] from O and the boundary, and clear of
        the hot spots (see the class docstring for the fast path). With ``stop_on_collision`` the
        exact tests are skipped once a collision is certain (the result is then only
        meaningful as "all free or not")."""
        poses = np.atleast_2d(poses)
        margins = np.broadcast_to(np.asarray(margins, dtype=float), (len(poses),))
        pts = self.axis_points(poses)
        i, j, inside = self._grid_index(pts)
        nc = self._n_cover
        sure_hit = np.any(self._hit_grid[i[:, nc:], j[:, nc:]] | ~inside[:, nc:], axis=1)
        uniform = len(poses) > 0 and margins[0] == margins.min() == margins.max()  # the common case: one margin
        if uniform:
            grid = self._free_grid(float(margins[0]))
            sure_free = np.all(grid[i[:, :nc], j[:, :nc]] & inside[:, :nc], axis=1)
        else:
            sure_free = np.zeros(len(poses), dtype=bool)
            for m in np.unique(margins):
                sel = margins == m
                grid = self._free_grid(float(m))
                sure_free[sel] = np.all(grid[i[sel, :nc], j[sel, :nc]] & inside[sel, :nc], axis=1)
        ok = sure_free & ~sure_hit
        hotspot_ok = self._hotspots_ok(poses, hotspots) if hotspots else np.ones(len(poses), dtype=bool)
        ok &= hotspot_ok
        if stop_on_collision and (np.any(sure_hit) or not np.all(hotspot_ok)):
            return ok
        todo = ~sure_free & ~sure_hit & hotspot_ok
        if uniform:
            if np.any(todo):
                sel = np.flatnonzero(todo)
                ok[sel] = in_cfree_many(self.grown(float(margins[0])), poses[sel])
            return ok
        for m in np.unique(margins[todo]):
            sel = np.flatnonzero(todo & (margins == m))
            ok[sel] = in_cfree_many(self.grown(float(m)), poses[sel])
        return ok

    def intrusion(self, poses: np.ndarray, hotspots) -> float:
        """Deepest intrusion [m] of the footprints of ``poses`` into the required distance of any
        hot spot (0 if all keep it)."""
        deepest = 0.0
        for h in hotspots:
            near = np.hypot(poses[:, 0] - h.point[0], poses[:, 1] - h.point[1]) <= h.reach + self.vehicle.circumradius
            if np.any(near):
                dist = point_rect_distance(self.vehicle, poses[near], h.point)
                deepest = max(deepest, float(np.max(h.distance - dist)))
        return deepest

    def _hotspots_ok(self, poses: np.ndarray, hotspots) -> np.ndarray:
        ok = np.ones(len(poses), dtype=bool)
        for h in hotspots:
            near = np.hypot(poses[:, 0] - h.point[0], poses[:, 1] - h.point[1]) <= h.reach + self.vehicle.circumradius
            if np.any(near):
                dist = point_rect_distance(self.vehicle, poses[near], h.point)
                ok[np.flatnonzero(near)[dist < h.distance]] = False
        return ok

    def grown(self, margin: float) -> Scene:
        """The scene with the vehicle grown by ``margin`` (cached; its collision index is reused)."""
        key = round(float(margin), 6)
        if key not in self._grown:
            self._grown[key] = replace(self.scene, vehicle=inflated_vehicle(self.vehicle, key))
        return self._grown[key]

    def free(self, poses: np.ndarray, margin: float, hotspots: tuple[HotSpot, ...] = ()) -> np.ndarray:
        """:meth:`free_many` with one margin [m] for all poses. ``(N,)`` bool."""
        return self.free_many(poses, np.full(len(np.atleast_2d(poses)), float(margin)), hotspots)

    def clearance(self, poses: np.ndarray) -> np.ndarray:
        """Approximate footprint clearance [m] per pose (SDF on the outline; ranking only)."""
        poses = np.atleast_2d(poses)
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        ox, oy = self.outline[:, 0], self.outline[:, 1]
        xs = poses[:, None, 0] + c[:, None] * ox[None] - s[:, None] * oy[None]
        ys = poses[:, None, 1] + s[:, None] * ox[None] + c[:, None] * oy[None]
        return self._sdf_fast(np.stack([xs, ys], axis=-1)).min(axis=1)

    def clearance_nearest(self, poses: np.ndarray) -> np.ndarray:
        """:meth:`clearance` with nearest-node lookups (up to ``h / sqrt(2)`` coarser; estimates)."""
        poses = np.atleast_2d(poses)
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        ox, oy = self.outline[:, 0], self.outline[:, 1]
        xs = poses[:, None, 0] + c[:, None] * ox[None] - s[:, None] * oy[None]
        ys = poses[:, None, 1] + s[:, None] * ox[None] + c[:, None] * oy[None]
        i, j, inside = self._grid_index(np.stack([xs, ys], axis=-1))
        return np.where(inside, self.sdf.values[i, j], -1.0e3).min(axis=1)

    def openness(self, xy: np.ndarray) -> np.ndarray:
        """Distance [m] from points ``(..., 2)`` to the nearest obstacle or wall (the SDF)."""
        return self._sdf_fast(np.asarray(xy, dtype=float))


class Connector:
    """Dubins single-gear connections with the radii of the segment OCP's initial guesses."""

    def __init__(self, free: FreeSpace, radius_factors=(1.0, 1.3, 1.8), spacing: float = 0.25, hermite: bool = True):
        self.free = free
        self.spacing = float(spacing)
        r_min = free.vehicle.min_turning_radius
        self.kmax = free.vehicle.max_curvature
        self.factors = tuple(float(f) for f in radius_factors)
        self.hermite = bool(hermite)  # the OCP also scores its Hermite candidate (parkmind.ocp.guess)
        self._spaces = {}
        for f in self.factors:
            space = ob.DubinsStateSpace(r_min * f)
            bounds = ob.RealVectorBounds(2)
            bounds.setLow(-OMPL_BOUND)
            bounds.setHigh(OMPL_BOUND)
            space.setBounds(bounds)
            self._spaces[f] = (space, space.allocState(), space.allocState(), space.allocState())

    def screen(self, x, targets: np.ndarray, outgoing: bool, max_length: float = math.inf):
        """Screen of the guesses between pose ``x`` and every pose of ``targets`` ``(M, 3)``:
        forward paths x -> target (``outgoing``) or target -> x (a reverse segment uses the
        forward path read backwards).

        The candidates are the OCP's (:func:`parkmind.ocp.guess.path_candidates`: Dubins radii and
        the Hermite curve), their overlap the "certainly colliding" samples
        (:meth:`FreeSpace.surely_hit`, about ``SCREEN_SPACING`` apart; a Hermite curve more
        curved than ``HERMITE_CURVATURE x kappa_max`` counts ``UNDRIVABLE``). Returns
        ``(passes, length, factor, colliding)`` arrays ``(M,)`` for the best candidate in the
        OCP's order (least overlap, then shortest): whether it is at most ``max_length`` [m]
        long and not certainly colliding, its length [m], its radius factor (``HERMITE`` for the
        Hermite curve) and its overlap [m] of path (inf: every guess too long)."""
        m = len(targets)
        x = np.asarray(x, dtype=float)[None, :]
        a, b = (x, targets) if outgoing else (targets, x)
        lengths, hits, factors, kappas = [], [], [], []
        clean_dubins = np.zeros(m, dtype=bool)
        for k_f, f in enumerate(self.factors):
            lf = np.full(m, np.inf)
            hf = np.full(m, np.inf)
            todo = np.arange(m) if k_f == 0 else np.flatnonzero(~clean_dubins)
            if len(todo):
                radius = self.free.vehicle.min_turning_radius * f
                lt, turns, seg = dubins.shortest(a if len(a) == 1 else a[todo], b if len(b) == 1 else b[todo], radius)
                lf[todo] = lt
                short = np.flatnonzero(np.isfinite(lt) & (lt <= max_length))
                if len(short):
                    k = int(min(SCREEN_MAX_SAMPLES, max(4, math.ceil(float(lt[short].max()) / SCREEN_SPACING))))
                    fractions = np.linspace(0.0, 1.0, k + 2)[1:-1]
                    a_sel = a if len(a) == 1 else a[todo[short]]
                    poses = dubins.sample(a_sel, turns[short], seg[short], radius, fractions)
                    hit = self.free.surely_hit(poses.reshape(-1, 3)).reshape(len(short), -1)
                    hf[todo[short]] = hit.sum(axis=1) * (lt[short] / (k + 1))
            clean_dubins |= hf == 0.0
            lengths.append(lf)
            hits.append(hf)
            factors.append(f)
            kappas.append(np.zeros(m))
        if self.hermite:  # the OCP's Hermite candidate competes on the same rule
            chord = np.hypot(b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]) * np.ones(m)
            k = int(min(SCREEN_MAX_SAMPLES, max(4, math.ceil(2.0 * float(chord.max(initial=0.0)) / SCREEN_SPACING))))
            poses, lh, kappa = hermite.sample(a, b, 1, np.linspace(0.0, 1.0, k + 2))
            hh = np.full(m, np.inf)
            short = np.flatnonzero((lh <= max_length) & (chord > 1e-6))
            if len(short):
                hit = self.free.surely_hit(poses[short, 1:-1].reshape(-1, 3)).reshape(len(short), -1)
                hh[short] = hit.sum(axis=1) * (lh[short] / (k + 1))
            lengths.append(np.where(chord > 1e-6, lh, np.inf))
            hits.append(hh)
            factors.append(HERMITE)
            kappas.append(kappa)
        L, H, K = np.stack(lengths), np.stack(hits), np.stack(kappas)  # (C, M)
        F = np.broadcast_to(np.asarray(factors)[:, None], L.shape)
        # an undrivable Hermite curve is only a wasted first try: the OCP retries with the next
        # candidate (docs/ocp.md), so it counts as colliding here
        undrivable = (F == HERMITE) & (K > HERMITE_CURVATURE * self.kmax)
        H = np.where(undrivable, np.maximum(H, UNDRIVABLE), H)
        # the OCP's order among what is left: least overlap, then shortest
        order = np.lexsort((L, H), axis=0)[0]
        cols = np.arange(m)
        length, overlap, factor = L[order, cols], H[order, cols], F[order, cols]
        passes = (overlap == 0.0) & (length <= max_length)
        return passes, length, factor, overlap

    def estimate(self, a, b, direction: int, factor: float) -> tuple[float, float, float]:
        """Cheap approximate ``(length [m], clearance [m], total turn [rad])`` of one guess (numpy
        Dubins or Hermite, SDF clearance on the footprint outline every ``ESTIMATE_SPACING``)."""
        p, q = (a, b) if direction > 0 else (b, a)
        if factor == HERMITE:
            chord = float(np.hypot(q[0] - p[0], q[1] - p[1]))
            k = int(min(SCREEN_MAX_SAMPLES, max(2, math.ceil(1.2 * chord / ESTIMATE_SPACING))))
            poses, lh, _ = hermite.sample(np.asarray(p, dtype=float)[None], np.asarray(q, dtype=float)[None], 1,
                                          np.linspace(0.0, 1.0, k + 2))
            turn = float(np.sum(np.abs(np.diff(np.unwrap(poses[0, :, 2])))))
            return float(lh[0]), float(np.min(self.free.clearance_nearest(poses[0, 1:-1]))), turn
        radius = self.free.vehicle.min_turning_radius * factor
        lf, turns, seg = dubins.shortest(np.asarray(p, dtype=float)[None], np.asarray(q, dtype=float)[None], radius)
        length = float(lf[0])
        if not math.isfinite(length):
            return length, -math.inf, math.inf
        k = int(min(SCREEN_MAX_SAMPLES, max(2, math.ceil(length / ESTIMATE_SPACING))))
        poses = dubins.sample(np.asarray(p, dtype=float)[None], turns, seg, radius, np.linspace(0.0, 1.0, k + 2)[1:-1])[0]
        turn = float(np.sum(np.abs(turns[0]) * seg[0]) / radius)
        return length, float(np.min(self.free.clearance_nearest(poses))), turn

    def exact_clearance(self, a, b, direction: int, factor: float) -> float:
        """Exact smallest signed footprint clearance [m] along one guess (shapely, every
        ``sample_spacing``; ends excluded), for rationales."""
        poses = self.path(np.asarray(a, dtype=float), np.asarray(b, dtype=float), direction, factor)
        inner = poses[1:-1]
        return float(np.min(clearances(self.free.scene, inner))) if len(inner) else math.inf

    def length(self, a, b, factor: float | None = None) -> float:
        """Length [m] of the forward guess from ``a`` to ``b``: Dubins with radius ``factor x R_min``,
        or the Hermite curve for ``factor == HERMITE``."""
        if factor == HERMITE:
            return float(hermite.sample(np.asarray(a, dtype=float)[None], np.asarray(b, dtype=float)[None], 1,
                                        np.linspace(0.0, 1.0, 41))[1][0])
        space, sa, sb, _ = self._spaces[self.factors[0] if factor is None else factor]
        _set(sa, a)
        _set(sb, b)
        return float(space.distance(sa, sb))

    def forward_path(self, a, b, factor: float, spacing: float | None = None) -> np.ndarray:
        """Poses ``(M, 3)`` of the forward Dubins path a -> b, at most ``spacing`` (default: the
        connector's) apart, both ends included."""
        space, sa, sb, m = self._spaces[factor]
        _set(sa, a)
        _set(sb, b)
        length = float(space.distance(sa, sb))
        count = max(2, int(math.ceil(length / (spacing or self.spacing))) + 1)
        out = np.empty((count, 3))
        for i in range(count):
            space.interpolate(sa, sb, i / (count - 1), m)
            out[i, 0], out[i, 1], out[i, 2] = m.getX(), m.getY(), m.getYaw()
        out[0], out[-1] = a, b
        return out

    def path(self, a, b, direction: int, factor: float, spacing: float | None = None) -> np.ndarray:
        """Poses from ``a`` to ``b`` of the single-gear guess in ``direction`` (+1 / -1): the
        Dubins path of radius ``factor x R_min``, or the OCP's Hermite curve (``HERMITE``)."""
        if factor == HERMITE:
            veh = self.free.vehicle
            _, poses, _ = hermite_path(a, b, direction, veh.wheelbase, veh.max_steer, spacing or self.spacing)
            return poses
        if direction > 0:
            return self.forward_path(a, b, factor, spacing)
        return self.forward_path(b, a, factor, spacing)[::-1].copy()

    def reach(self, a, b, direction: int, margin: float, hotspots: tuple[HotSpot, ...] = (),
              max_length: float = math.inf, end_clearance: tuple[float, float] | None = None,
              need_overlap: bool = False) -> Reach:
        """Test the single-gear connection a -> b (see the module docstring).

        The candidates are taken in the OCP's own order -- among the Dubins radii and the Hermite
        curve, the least overlapping (at zero margin, samples ``sample_spacing`` apart), then the
        shortest -- and the first of the ``OCP_TRIES`` the OCP would try that keeps ``margin``
        and the hot spots (a Hermite guess must also be drivable, ``HERMITE_CURVATURE``) makes
        the connection reachable. With ``need_overlap`` the colliding length is measured on every
        sample (no early exit)."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        cands = []
        for f in self.factors + ((HERMITE,) if self.hermite else ()):
            if f == HERMITE and np.hypot(*(b[:2] - a[:2])) < 1e-6:
                continue
            length = self.length(b, a, f) if direction < 0 else self.length(a, b, f)
            if length > max_length:
                continue
            coarse = self.path(a, b, direction, f, COARSE_FACTOR * self.spacing)
            hit = self.free.surely_hit(coarse[1:-1]) if len(coarse) > 2 else np.zeros(0, dtype=bool)
            if np.any(hit):
                cands.append((COARSE_FACTOR * self.spacing * float(hit.sum()), length, f, None))
                continue
            poses = self.path(a, b, direction, f)
            overlap = float(np.count_nonzero(~self.free.free(poses, 0.0))) * self.spacing
            cands.append((overlap, length, f, poses))
        if not cands:
            return Reach(direction, False, self.factors[0], math.inf, -math.inf, math.inf, math.inf)
        best: Reach | None = None
        # the OCP's order (least overlap, then shortest); it retries up to OCP_TRIES candidates
        for _overlap, length, f, poses in sorted(cands, key=lambda c: (c[0], c[1]))[:OCP_TRIES]:
            if poses is None:
                poses = self.path(a, b, direction, f)
            ok = self._check(poses, margin, (), end_clearance, stop=not need_overlap)
            colliding = float(np.count_nonzero(~ok)) * self.spacing
            intrusion = self.free.intrusion(poses, hotspots)
            turn = float(np.sum(np.abs(np.diff(np.unwrap(poses[:, 2])))))
            if f == HERMITE:
                p, q = (a, b) if direction > 0 else (b, a)
                kappa = float(hermite.sample(p[None], q[None], 1, np.linspace(0.0, 1.0, 41))[2][0])
                if kappa > HERMITE_CURVATURE * self.kmax:
                    colliding = max(colliding, UNDRIVABLE)
            if colliding == 0.0 and intrusion == 0.0:
                inner = poses[1:-1:2]
                clear = float(np.min(self.free.clearance(inner))) if len(inner) else math.inf
                return Reach(direction, True, f, length, clear, 0.0, turn)
            cand = Reach(direction, False, f, length, -math.inf, colliding, turn, intrusion)
            if best is None or (cand.colliding, cand.intrusion) < (best.colliding, best.intrusion):
                best = cand
        return best

    def _check(self, poses: np.ndarray, margin: float, hotspots, end_clearance=None, stop: bool = True) -> np.ndarray:
        """Margin test of a path whose end poses may themselves be tighter than the margin: within
        ``END_RELIEF`` of such an end only membership in C_free is required (as the OCP ramps its
        margin up from a tight start)."""
        free = self.free
        ends = free.clearance(poses[[0, -1]]) if end_clearance is None else end_clearance
        margins = np.full(len(poses), float(margin))
        if ends[0] < margin + 0.02 or ends[1] < margin + 0.02:
            s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
            if ends[0] < margin + 0.02:
                margins[s <= END_RELIEF] = 0.0
            if ends[1] < margin + 0.02:
                margins[s >= s[-1] - END_RELIEF] = 0.0
        return free.free_many(poses, margins, hotspots, stop_on_collision=stop)


def _set(state, pose) -> None:
    state.setX(float(pose[0]))
    state.setY(float(pose[1]))
    state.setYaw(float(pose[2]))
