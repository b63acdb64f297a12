"""Free-space distance to the goal: the search's second lower bound (besides Reeds-Shepp).

The disc of radius ``r_ref = min(rear_overhang, width / 2)`` around the reference point (the rear
axle) lies in the footprint, so in every collision-free pose the reference point is at least
``r_ref`` from the obstacles and the walls. The length of any path of the reference point is
therefore at least its shortest path through the region ``{sdf >= r_ref}``, which is computed
once per scene by Dijkstra on a ``GRID`` m 8-connected grid (``scipy.sparse.csgraph``) and
scaled by ``SAFETY`` (grid paths are up to 8 % longer than straight lines) minus one cell
diagonal. Unlike Reeds-Shepp it sees walls: it makes an L corridor or a detour around a
partition cost what it costs. Cells it cannot reach (the grid is conservative) read 0: no
information rather than a wrong bound.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from parkmind.decision.geometric.reach import FreeSpace

GRID = 0.25  # [m] cell size
SAFETY = 0.9  # [-] scale keeping the grid distance a lower bound of the true path length


class GoalDistance:
    """``distance(xy)`` [m]: lower bound of the reference-point path length from ``xy`` to the goal."""

    def __init__(self, free: FreeSpace, goal_xy, start_xy=None):
        veh = free.vehicle
        r_ref = min(veh.rear_overhang, veh.half_width) - free.sdf_error - GRID * math.sqrt(0.5)
        x0, y0, x1, y1 = free.scene.bounds
        self.origin = np.array([x0, y0])
        nx = int(math.ceil((x1 - x0) / GRID)) + 1
        ny = int(math.ceil((y1 - y0) / GRID)) + 1
        self.shape = (ny, nx)
        gx, gy = np.meshgrid(x0 + GRID * np.arange(nx), y0 + GRID * np.arange(ny))
        ok = free.openness(np.stack([gx, gy], axis=-1)) >= r_ref
        idx = np.arange(nx * ny).reshape(ny, nx)
        rows, cols, w = [], [], []
        for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
            j0, j1 = max(0, -dj), nx - max(0, dj)
            a, ia = ok[: ny - di, j0:j1], idx[: ny - di, j0:j1]
            b, ib = ok[di:, j0 + dj: j1 + dj], idx[di:, j0 + dj: j1 + dj]
            both = a & b
            rows.append(ia[both])
            cols.append(ib[both])
            w.append(np.full(int(both.sum()), GRID * math.hypot(di, dj)))
        rows, cols, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(w)
        graph = coo_matrix((w, (rows, cols)), shape=(nx * ny, nx * ny)).tocsr()
        src = self._nearest_free(ok, goal_xy)
        dist = dijkstra(graph, directed=False, indices=src) if src is not None else np.full(nx * ny, np.inf)
        self.values = dist.reshape(ny, nx)

    def _nearest_free(self, ok: np.ndarray, xy) -> int | None:
        free_idx = np.flatnonzero(ok.ravel())
        if len(free_idx) == 0:
            return None
        ny, nx = self.shape
        ii, jj = np.divmod(free_idx, nx)
        pts = self.origin + GRID * np.column_stack([jj, ii])
        return int(free_idx[np.argmin(np.hypot(pts[:, 0] - xy[0], pts[:, 1] - xy[1]))])

    def distance(self, xy: np.ndarray) -> np.ndarray:
        """Lower bound [m] per point ``(N, 2)`` (0 where the grid does not reach the goal)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        ny, nx = self.shape
        f = (xy - self.origin) / GRID
        j = np.clip(np.rint(f[:, 0]).astype(int), 0, nx - 1)
        i = np.clip(np.rint(f[:, 1]).astype(int), 0, ny - 1)
        d = self.values[i, j]
        return np.where(np.isfinite(d), np.maximum(SAFETY * d - GRID * math.sqrt(2.0), 0.0), 0.0)
