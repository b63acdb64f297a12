"""2-D A* on an occupancy grid: the holonomic reference path of the Direct OCP baseline.

Grid. Square cells of ``resolution`` [m] over the workspace's bounding box; a cell is *free* if
its centre lies in ``W \\ O`` shrunk by ``inflation`` [m] (default the vehicle's half width: the
obstacles and the outside of W inflated by it, ``shapely`` negative buffer). The path is for the
reference point only; the footprint's length and heading are ignored on purpose (this baseline's
reference is holonomic).

Search. 8-connected A* with the octile distance as heuristic (consistent, so the path is a
shortest 8-connected path); a diagonal move needs both orthogonal neighbours free (no corner
cutting). Start and goal positions whose cell is not free (a reference point closer than the
half width to an obstacle behind it, e.g. a car parked against a wall) are connected to the
nearest free cell within ``snap_radius`` by a straight line.

Post-processing (:func:`shortcut`): line-of-sight string pulling over free cells, so the
reference is a polyline with few vertices instead of 45-degree zig-zags.
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass

import numpy as np
import shapely

from parkmind.scene.scene import Scene

GRID_RESOLUTION = 0.2  # [m] cell size
SNAP_RADIUS = 1.5  # [m] start / goal may be this far from their nearest free cell
LOS_SPACING = 0.5  # [-] line-of-sight samples per cell size
DEADLINE_EVERY = 2000  # [-] expansions between wall-clock checks

_NEIGHBOURS = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """``free[i, j]``: cell ``(i, j)`` (x index, y index) may host the reference point."""

    free: np.ndarray  # (nx, ny) bool
    origin: tuple[float, float]  # [m] lower-left corner of cell (0, 0)
    resolution: float  # [m]
    inflation: float  # [m]

    @classmethod
    def of(cls, scene: Scene, resolution: float = GRID_RESOLUTION, inflation: float | None = None) -> "OccupancyGrid":
        if resolution <= 0.0:
            raise ValueError(f"grid resolution must be > 0 [m], got {resolution}")
        infl = scene.vehicle.half_width if inflation is None else float(inflation)
        minx, miny, maxx, maxy = scene.workspace.bounds
        nx, ny = int(math.ceil((maxx - minx) / resolution)), int(math.ceil((maxy - miny) / resolution))
        cx = minx + resolution * (np.arange(nx) + 0.5)
        cy = miny + resolution * (np.arange(ny) + 0.5)
        gx, gy = np.meshgrid(cx, cy, indexing="ij")
        region = scene.free_space.buffer(-infl) if infl > 0.0 else scene.free_space
        return cls(shapely.contains_xy(region, gx, gy), (minx, miny), float(resolution), infl)

    @property
    def shape(self) -> tuple[int, int]:
        return self.free.shape  # type: ignore[return-value]

    def cell(self, x: float, y: float) -> tuple[int, int]:
        return (int(math.floor((x - self.origin[0]) / self.resolution)),
                int(math.floor((y - self.origin[1]) / self.resolution)))

    def centre(self, cells) -> np.ndarray:
        """Centres ``(M, 2)`` [m] of cells ``(M, 2)``."""
        c = np.asarray(cells, dtype=float)
        return np.asarray(self.origin) + self.resolution * (c + 0.5)

    def inside(self, i: int, j: int) -> bool:
        return 0 <= i < self.free.shape[0] and 0 <= j < self.free.shape[1]

    def is_free(self, i: int, j: int) -> bool:
        return self.inside(i, j) and bool(self.free[i, j])

    def nearest_free(self, x: float, y: float, radius: float) -> tuple[int, int] | None:
        """The free cell whose centre is nearest to ``(x, y)`` within ``radius`` [m], or None."""
        i0, j0 = self.cell(x, y)
        r = int(math.ceil(radius / self.resolution)) + 1
        lo_i, hi_i = max(0, i0 - r), min(self.free.shape[0], i0 + r + 1)
        lo_j, hi_j = max(0, j0 - r), min(self.free.shape[1], j0 + r + 1)
        ii, jj = np.nonzero(self.free[lo_i:hi_i, lo_j:hi_j])
        if not len(ii):
            return None
        cells = np.column_stack([ii + lo_i, jj + lo_j])
        d = np.hypot(*(self.centre(cells) - [x, y]).T)
        k = int(np.argmin(d))
        return (int(cells[k, 0]), int(cells[k, 1])) if d[k] <= radius else None

    def line_free(self, a, b) -> bool:
        """Whether every cell met by the segment ``a -> b`` ([m]) is free (sampled every
        ``LOS_SPACING`` cells)."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = max(2, int(math.ceil(np.hypot(*(b - a)) / (LOS_SPACING * self.resolution))) + 1)
        pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        idx = np.floor((pts - np.asarray(self.origin)) / self.resolution).astype(int)
        ok = (idx[:, 0] >= 0) & (idx[:, 0] < self.free.shape[0]) & (idx[:, 1] >= 0) & (idx[:, 1] < self.free.shape[1])
        return bool(np.all(ok) and np.all(self.free[idx[ok, 0], idx[ok, 1]]))


@dataclass(frozen=True, eq=False)
class GridPath:
    """Result of :func:`grid_astar`. ``points (M, 2)`` [m] run from the start position to the
    goal position (cell centres in between); empty on failure."""

    success: bool
    status: str  # "found" | "no_path" | "budget_exhausted" | "start_blocked" | "goal_blocked"
    message: str
    points: np.ndarray
    expansions: int
    time: float  # [s]
    grid: OccupancyGrid

    @property
    def length(self) -> float:
        return float(np.sum(np.hypot(*np.diff(self.points, axis=0).T))) if len(self.points) > 1 else 0.0


def _octile(di: int, dj: int) -> float:
    a, b = abs(di), abs(dj)
    return (max(a, b) - min(a, b)) + math.sqrt(2.0) * min(a, b)


def _astar(free: np.ndarray, start: tuple[int, int], goal: tuple[int, int], deadline: float | None):
    """Cells of a shortest 8-connected path (list of (i, j)), the expansion count and a status."""
    nx, ny = free.shape
    g = {start: 0.0}
    parent: dict = {start: None}
    heap = [(_octile(goal[0] - start[0], goal[1] - start[1]), 0, start)]
    closed = set()
    counter, expansions = 1, 0
    while heap:
        _, _, c = heapq.heappop(heap)
        if c in closed:
            continue
        if c == goal:
            out = []
            while c is not None:
                out.append(c)
                c = parent[c]
            return out[::-1], expansions, "found"
        closed.add(c)
        expansions += 1
        if deadline is not None and expansions % DEADLINE_EVERY == 0 and time.perf_counter() > deadline:
            return None, expansions, "budget_exhausted"
        i, j = c
        for di, dj in _NEIGHBOURS:
            a, b = i + di, j + dj
            if not (0 <= a < nx and 0 <= b < ny) or not free[a, b]:
                continue
            if di and dj and not (free[i + di, j] and free[i, j + dj]):
                continue  # no corner cutting
            n = (a, b)
            if n in closed:
                continue
            cost = g[c] + (math.sqrt(2.0) if di and dj else 1.0)
            if cost < g.get(n, math.inf):
                g[n] = cost
                parent[n] = c
                heapq.heappush(heap, (cost + _octile(goal[0] - a, goal[1] - b), counter, n))
                counter += 1
    return None, expansions, "no_path"


def shortcut(grid: OccupancyGrid, points: np.ndarray) -> np.ndarray:
    """Greedy line-of-sight string pulling: from each kept vertex jump to the farthest later
    point still visible over free cells. Endpoints are kept."""
    pts = np.asarray(points, dtype=float)
    if len(pts) <= 2:
        return pts
    out, i = [pts[0]], 0
    while i < len(pts) - 1:
        j = len(pts) - 1
        while j > i + 1 and not grid.line_free(pts[i], pts[j]):
            j -= 1
        out.append(pts[j])
        i = j
    return np.array(out)


def grid_astar(scene: Scene, *, resolution: float = GRID_RESOLUTION, inflation: float | None = None,
               snap_radius: float = SNAP_RADIUS, deadline: float | None = None) -> GridPath:
    """Shortest 8-connected path of the reference point from ``scene.start`` to ``scene.goal``
    over the free cells (see the module docstring); never raises on a failed search.
    ``deadline`` is a ``time.perf_counter()`` value."""
    t0 = time.perf_counter()
    grid = OccupancyGrid.of(scene, resolution, inflation)
    ends = []
    for label, pose in (("start", scene.start), ("goal", scene.goal)):
        c = grid.cell(pose.x, pose.y)
        if not grid.is_free(*c):
            c = grid.nearest_free(pose.x, pose.y, snap_radius)
        if c is None:
            why = (f"no free grid cell within {snap_radius} m of the {label} position (obstacles inflated by "
                   f"{grid.inflation:.3f} m)")
            return GridPath(False, f"{label}_blocked", why, np.zeros((0, 2)), 0, time.perf_counter() - t0, grid)
        ends.append(c)
    cells, expansions, status = _astar(grid.free, ends[0], ends[1], deadline)
    elapsed = time.perf_counter() - t0
    if cells is None:
        why = ("time budget exhausted" if status == "budget_exhausted"
               else "the goal cell is not connected to the start cell through free cells")
        return GridPath(False, status, f"{why} after {expansions} expansions", np.zeros((0, 2)), expansions, elapsed, grid)
    pts = np.vstack([[scene.start.x, scene.start.y], grid.centre(cells), [scene.goal.x, scene.goal.y]])
    return GridPath(True, "found", f"found after {expansions} expansions", pts, expansions, elapsed, grid)
