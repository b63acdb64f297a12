"""The search grid (cell keys of (x, y, theta)) and the holonomic-with-obstacles heuristic.

Holonomic heuristic (Dolgov et al. 2008, "non-holonomic-without-obstacles" is the Reeds–Shepp
part in :mod:`parkmind.search.reeds_shepp`): the shortest 8-connected grid distance from the goal
to every cell, through cells whose centre may host the reference point, by
``scipy.sparse.csgraph.dijkstra``.

Free cells. Whatever the heading, the footprint contains the disc of radius
``r_in = min(width / 2, rear_overhang, length - rear_overhang)`` around the reference point, so a
reference point closer than r_in to an obstacle or to the outside of W is always in collision. A
cell is *free* if its centre has clearance > ``r_in - h / sqrt(2)`` (h the cell size): then every
cell that contains a feasible reference point is free (conservative towards free), so a cell the
goal cannot be reached from really cannot reach the goal and pruning it is safe. Clearances come
from a negative ``shapely`` buffer of W \\ O; its polygonal arcs lie inside the true arcs, which
errs towards free as well.

Admissibility ("admissible-ish"): the grid distance runs between cell centres and along
8-connected moves, which overestimates the Euclidean length by up to 8 % (22.5-degree
directions); we subtract one cell size for the centre offsets at both ends but do not correct the
8 % (documented in docs/hybrid-astar.md; the search is weighted anyway).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene


def inscribed_radius(scene: Scene) -> float:
    """Radius [m] of the largest disc around the reference point inside every footprint."""
    v = scene.vehicle
    return min(v.half_width, v.rear_overhang, v.length - v.rear_overhang)


class HolonomicHeuristic:
    """Obstacle-aware distance-to-goal [m] of the reference point on a square grid of ``resolution``."""

    def __init__(self, scene: Scene, goal: Pose, resolution: float):
        self.h = h = float(resolution)
        minx, miny, maxx, maxy = scene.workspace.bounds
        self.origin = np.array([minx, miny])
        self.nx = int(math.ceil((maxx - minx) / h))
        self.ny = int(math.ceil((maxy - miny) / h))
        cx = minx + h * (np.arange(self.nx) + 0.5)
        cy = miny + h * (np.arange(self.ny) + 0.5)
        gx, gy = np.meshgrid(cx, cy, indexing="ij")
        margin = inscribed_radius(scene) - h / math.sqrt(2.0)
        region = scene.free_space.buffer(-margin) if margin != 0.0 else scene.free_space
        free = shapely.contains_xy(region, gx, gy)
        gi, gj = self.cell(goal.x, goal.y)
        if not (0 <= gi < self.nx and 0 <= gj < self.ny):
            raise ValueError(f"goal ({goal.x}, {goal.y}) lies outside the workspace bounds")
        free[gi, gj] = True
        self.free = free
        self.dist = self._dijkstra(free, gi * self.ny + gj)

    def _dijkstra(self, free: np.ndarray, source: int) -> np.ndarray:
        nx, ny, h = self.nx, self.ny, self.h
        ids = np.arange(nx * ny).reshape(nx, ny)
        rows, cols, w = [], [], []
        for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
            # cell (i, j) -> neighbour (i + di, j + dj), both inside the grid
            a = ids[0 : nx - di, max(0, -dj) : ny - max(0, dj)]
            b = ids[di:nx, max(0, dj) : ny + min(0, dj)]
            fa = free.ravel()[a.ravel()]
            fb = free.ravel()[b.ravel()]
            ok = fa & fb
            rows.append(a.ravel()[ok])
            cols.append(b.ravel()[ok])
            w.append(np.full(int(ok.sum()), h * math.hypot(di, dj)))
        r, c, ww = np.concatenate(rows), np.concatenate(cols), np.concatenate(w)
        graph = coo_matrix((ww, (r, c)), shape=(nx * ny, nx * ny)).tocsr()
        d = dijkstra(graph, directed=False, indices=source)
        return np.maximum(d - h, 0.0).reshape(nx, ny)

    def cell(self, x, y):
        """Cell indices ``(i, j)`` of positions (scalars or arrays)."""
        i = np.floor((np.asarray(x) - self.origin[0]) / self.h).astype(int)
        j = np.floor((np.asarray(y) - self.origin[1]) / self.h).astype(int)
        return i, j

    def __call__(self, x, y) -> np.ndarray:
        """Heuristic values [m] at positions (arrays); ``inf`` outside the grid or unreachable."""
        i, j = self.cell(x, y)
        inside = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        out = np.full(np.shape(i), math.inf)
        out[inside] = self.dist[i[inside], j[inside]]
        return out


class StateGrid:
    """Cells of the (x, y, theta) search lattice: integer keys for the closed/open bookkeeping."""

    def __init__(self, scene: Scene, xy_resolution: float, heading_bins: int):
        minx, miny, maxx, maxy = scene.workspace.bounds
        self.origin = (minx, miny)
        self.res = float(xy_resolution)
        self.nx = int(math.ceil((maxx - minx) / self.res)) + 1
        self.ny = int(math.ceil((maxy - miny) / self.res)) + 1
        self.nh = int(heading_bins)
        self.dh = 2.0 * math.pi / self.nh

    def keys(self, poses: np.ndarray) -> np.ndarray:
        """Integer cell keys ``(P,)`` of poses ``(P, 3)``; -1 outside the grid."""
        i = np.floor((poses[:, 0] - self.origin[0]) / self.res).astype(np.int64)
        j = np.floor((poses[:, 1] - self.origin[1]) / self.res).astype(np.int64)
        k = np.floor(np.mod(poses[:, 2], 2.0 * math.pi) / self.dh).astype(np.int64) % self.nh
        ok = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        return np.where(ok, (i * self.ny + j) * self.nh + k, -1)
