"""``direct-ocp``: a 2-D A* reference optimised by one signed-speed OCP (Table I, "Direct OCP").

1. :func:`~parkmind.planning.grid_astar.grid_astar`: shortest 8-connected path of the reference
   point over an occupancy grid whose obstacles are inflated by the vehicle's half width, then
   line-of-sight shortcutting.
2. :func:`holonomic_guess`: poses along that path with headings from its tangent (smoothed over
   ``HEADING_WINDOW``). The direction of travel is chosen at both ends so that the tangent agrees
   with the start and the goal heading (forward if ``cos(tangent - heading) >= 0``); if the two
   ends disagree, one cusp is placed late where the grid path has (nearly) the most room: the
   last point between 20 % and 80 % of its length whose distance to a blocked cell is at least
   ``CUSP_ROOM`` x the largest there; the heading is blended linearly through
   the half turn over ``CUSP_BLEND`` either side. Near both ends the heading is blended into the
   start and goal headings over ``END_BLEND``. This reference is holonomic, not kinematically
   feasible: making it feasible is left to the OCP, which is the point of this baseline (it is
   expected to fail in tight scenes; the paper reports 52.6 % success).
3. :func:`~parkmind.planning.refine.refine`: the signed-speed OCP (``v`` may change sign) with the
   shared model and constraints, the goal as exact terminal pose, validated per gear. ``N`` is
   chosen from the longer of the grid path and the obstacle-free Reeds–Shepp distance (a lower
   bound of any feasible path: a 2 m grid path for a turn-around would otherwise leave the OCP
   too few intervals to drive the K-turn under its travel bound per interval).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.ndimage import distance_transform_edt

from parkmind.planning.grid_astar import GRID_RESOLUTION, GridPath, grid_astar, shortcut
from parkmind.planning.interface import Budget, Planner, PlannerResult
from parkmind.planning.refine import RefineOptions, refine
from parkmind.scene.pose import wrap_angle
from parkmind.scene.scene import Scene
from parkmind.search.reeds_shepp import OmplReedsShepp

SAMPLE_SPACING = 0.1  # [m] spacing of the guess poses along the path
HEADING_WINDOW = 1.0  # [m] moving-average window of the tangent heading
END_BLEND = 3.0  # [m] heading blended into the start / goal heading over this length (at most 1/3 of the path)
CUSP_BLEND = 2.0  # [m] half turn at a cusp spread over this length either side (at most 1/5 of the path)
CUSP_RANGE = (0.2, 0.8)  # [-] a cusp is placed within this fraction of the path length
CUSP_ROOM = 0.9  # [-] ... at the latest point whose room is at least this fraction of the most room there


@dataclass(frozen=True)
class DirectOCPOptions:
    """Settings of the Direct OCP baseline."""

    grid_resolution: float = GRID_RESOLUTION  # [m]
    inflation: float | None = None  # [m] obstacle inflation; None: the vehicle's half width
    refine: RefineOptions = field(default_factory=RefineOptions)


def _resample(points: np.ndarray, spacing: float) -> np.ndarray:
    seg = np.hypot(*np.diff(points, axis=0).T)
    keep = np.concatenate([[True], seg > 1e-9])
    points = points[keep]
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    if s[-1] <= 1e-9:
        return points[:1].repeat(2, axis=0)
    grid = np.linspace(0.0, s[-1], max(2, int(math.ceil(s[-1] / spacing)) + 1))
    return np.column_stack([np.interp(grid, s, points[:, 0]), np.interp(grid, s, points[:, 1])])


def _ramp(s: np.ndarray, length: float) -> np.ndarray:
    """1 at s = 0 falling linearly to 0 at s = length."""
    return np.clip(1.0 - s / max(length, 1e-9), 0.0, 1.0)


def holonomic_guess(scene: Scene, path: GridPath) -> tuple[np.ndarray, np.ndarray, dict]:
    """Poses ``(K, 3)`` and directions ``(K,)`` along a grid path (see the module docstring),
    plus a JSON-ready description (directions at the ends, cusp position)."""
    pts = _resample(shortcut(path.grid, path.points), SAMPLE_SPACING)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    S = float(s[-1])
    seg_heading = np.unwrap(np.arctan2(*np.diff(pts, axis=0).T[::-1]))
    tangent = np.append(seg_heading, seg_heading[-1])
    w = max(1, int(round(HEADING_WINDOW / SAMPLE_SPACING)))
    if len(tangent) > 2 * w:
        padded = np.concatenate([np.full(w, tangent[0]), tangent, np.full(w, tangent[-1])])
        tangent = np.convolve(padded, np.ones(2 * w + 1) / (2 * w + 1), mode="valid")
    start, goal = scene.start, scene.goal
    d0 = 1 if math.cos(tangent[0] - start.theta) >= 0.0 else -1
    d1 = 1 if math.cos(tangent[-1] - goal.theta) >= 0.0 else -1
    heading = tangent + np.where(d0 < 0, math.pi, 0.0)
    directions = np.full(len(s), d0)
    info = {"length": S, "direction_start": d0, "direction_goal": d1, "cusp_s": None}
    if d0 != d1:
        free = path.grid.free
        room = distance_transform_edt(free) * path.grid.resolution
        cells = np.floor((pts - np.asarray(path.grid.origin)) / path.grid.resolution).astype(int)
        cells[:, 0] = np.clip(cells[:, 0], 0, free.shape[0] - 1)
        cells[:, 1] = np.clip(cells[:, 1], 0, free.shape[1] - 1)
        clearance = room[cells[:, 0], cells[:, 1]]
        window = (s >= CUSP_RANGE[0] * S) & (s <= CUSP_RANGE[1] * S)
        if window.any():
            roomy = np.flatnonzero(window & (clearance >= CUSP_ROOM * clearance[window].max()))
            k = int(roomy[-1])  # the latest place with (nearly) the most room: turn around late
        else:
            k = len(s) // 2
        sc = float(s[k])
        directions[k:] = d1
        # after the cusp the heading is the tangent flipped once more: choose the half turn that
        # keeps the total rotation from the start heading smaller
        after = heading + math.pi
        if abs(after[-1] - heading[0]) > abs(after[-1] - 2.0 * math.pi - heading[0]):
            after = after - 2.0 * math.pi
        blend = min(CUSP_BLEND, 0.2 * S)
        lam = np.clip((s - (sc - blend)) / (2.0 * blend), 0.0, 1.0)
        heading = (1.0 - lam) * heading + lam * after
        info["cusp_s"] = sc
    blend = min(END_BLEND, S / 3.0)
    heading = heading + wrap_angle(start.theta - heading[0]) * _ramp(s, blend)
    heading = heading + wrap_angle(goal.theta - heading[-1]) * _ramp(S - s, blend)
    poses = np.column_stack([pts, heading])
    poses[0] = start.as_array()
    poses[-1, :2] = goal.x, goal.y
    return poses, directions, info


class DirectOCPPlanner(Planner):
    """2-D A* reference + one signed-speed OCP over the whole task."""

    name = "direct-ocp"

    def __init__(self, options: DirectOCPOptions | None = None):
        self.options = options or DirectOCPOptions()

    def describe(self) -> dict:
        return {"name": self.name, "options": asdict(self.options)}

    def _plan(self, scene: Scene, budget: Budget) -> PlannerResult:
        o = self.options
        path = grid_astar(scene, resolution=o.grid_resolution, inflation=o.inflation, deadline=budget.deadline)
        timing = {"grid_search": path.time}
        diag = {"grid_status": path.status, "grid_message": path.message, "grid_expansions": path.expansions,
                "grid_path_length": path.length if path.success else None,
                "inflation": path.grid.inflation, "grid_resolution": path.grid.resolution}
        if not path.success:
            status = "budget_exhausted" if path.status == "budget_exhausted" else "no_path"
            return self.failure(status, f"2-D A*: {path.message}", timing, diagnostics=diag, raw=path)
        poses, directions, info = holonomic_guess(scene, path)
        rs = OmplReedsShepp(scene.vehicle.min_turning_radius).distance(scene.start.as_array(), scene.goal.as_array())
        info["reeds_shepp_length"] = rs
        diag["guess"] = info
        return refine(self, scene, poses, budget, timing, diag, o.refine, directions=directions,
                      label="2-D A* path with tangent headings", raw=path, min_length=rs)
