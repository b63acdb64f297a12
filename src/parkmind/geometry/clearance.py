"""Full-footprint signed clearance s_c of the segment OCP (eq. 7): per obstacle and to the boundary.

Sign convention, per constraint c (obstacle j, or the workspace boundary):

* ``s > 0``: the Euclidean distance between the footprint F(p) and obstacle j, resp. between
  F(p) and the boundary of W while F(p) lies inside W.
* ``s <= 0``: minus the penetration depth -- the exact minimum translation length (heading held
  fixed) after which the pair is touch-free, resp. after which F lies inside W. It is the distance
  from the reference point to the boundary of the translational C-obstacle (see
  :mod:`parkmind.geometry.cspace`), never a sampled estimate. Touching gives 0.

So obstacle j is in collision iff ``s_j <= 0`` and the boundary is violated iff ``s_W < 0``
(closed sets, as :meth:`Scene.pose_violations`). ``s`` is continuous in the pose and
1-Lipschitz in the position.

Columns of :func:`clearance_matrix`: obstacles ``0..M-1`` in scene order, then the boundary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import shapely
from shapely.geometry import Point

from parkmind.geometry.cspace import (
    as_pose_array,
    obstacle_cobstacle,
    scene_index,
    workspace_free_positions,
)
from parkmind.geometry.footprint import footprint, footprint_corners, footprints
from parkmind.scene.scene import Scene

ClearanceKind = Literal["obstacle", "boundary"]


@dataclass(frozen=True, eq=False)
class Clearance:
    """The binding (smallest) signed clearance of one pose.

    ``value`` [m] (see module docstring); ``kind`` ``'obstacle'`` or ``'boundary'``; ``index`` the
    obstacle index, or the index of the workspace edge (in the order of the exterior ring, then
    interior rings) nearest to ``point_on_environment``. ``point_on_vehicle`` and
    ``point_on_environment`` (local frame, [m], shape (2,)) are the witness pair with
    ``|point_on_vehicle - point_on_environment| == |value|``: the closest points if ``value > 0``;
    if ``value < 0``, the environment point where the vehicle would touch after the minimum
    escape translation d, and the vehicle point that would move there
    (``point_on_environment - point_on_vehicle == d``). If the vehicle fits nowhere in W at this
    heading, ``value`` is ``-inf``, ``index`` is -1 and the points are NaN.
    """

    value: float  # [m]
    kind: ClearanceKind
    index: int
    point_on_vehicle: np.ndarray  # (2,) [m]
    point_on_environment: np.ndarray  # (2,) [m]

    @property
    def escape_translation(self) -> np.ndarray:
        """``point_on_environment - point_on_vehicle`` [m]: for ``value < 0`` the minimum
        translation that resolves the penetration."""
        return self.point_on_environment - self.point_on_vehicle


# -- exact penetration depths via the translational C-obstacle ------------------------------------
def _escape_point(q: np.ndarray, target, *, inside: bool):
    """Nearest point to ``q`` on the boundary of ``target`` (``inside=True``) or of the region
    ``target`` itself (``inside=False``; q outside it). Returns ``(distance, point)``."""
    geom = target.boundary if inside else target
    if geom.is_empty:
        return math.inf, np.full(2, np.nan)
    line = shapely.shortest_line(Point(q), geom)
    qs = np.asarray(line.coords)[1]
    return float(np.hypot(*(qs - q))), qs


def obstacle_penetration(scene: Scene, pose, j: int) -> float:
    """Penetration depth [m] of ``F(pose)`` into obstacle ``j`` (0 if they do not intersect)."""
    p = as_pose_array(pose)
    if not footprint(scene.vehicle, p).intersects(scene.obstacles[j]):
        return 0.0
    co = obstacle_cobstacle(scene.obstacles[j], scene.vehicle, p[2])
    return _escape_point(p[:2], co, inside=True)[0]


def boundary_penetration(scene: Scene, pose) -> float:
    """Minimum translation [m] that brings ``F(pose)`` inside W (0 if inside; inf if impossible)."""
    p = as_pose_array(pose)
    if scene_index(scene).workspace.contains(footprint(scene.vehicle, p)):
        return 0.0
    return _escape_point(p[:2], workspace_free_positions(scene, p[2]), inside=False)[0]


def _nearest_edge(scene: Scene, point: np.ndarray) -> int:
    if not np.all(np.isfinite(point)):
        return -1
    return int(np.argmin(shapely.distance(scene_index(scene).edge_lines, Point(point))))


def signed_clearance(scene: Scene, pose) -> Clearance:
    """The binding full-footprint signed clearance of ``pose`` (min over obstacles and boundary)
    with its witness points; see :class:`Clearance`."""
    p = as_pose_array(pose)
    q, theta = p[:2], p[2]
    idx = scene_index(scene)
    vehicle = scene.vehicle
    fp = footprint(vehicle, p)

    # obstacles: distance if apart, else exact depth through CO_j(theta)
    best: tuple[float, str, int] | None = None
    cache: dict[int, tuple[float, np.ndarray]] = {}
    if len(idx.obstacles):
        hits = shapely.intersects(idx.obstacles, fp)
        dist = shapely.distance(idx.obstacles, fp)
        for j in range(len(idx.obstacles)):
            if hits[j]:
                depth, qs = _escape_point(q, obstacle_cobstacle(scene.obstacles[j], vehicle, theta), inside=True)
                cache[j] = (depth, qs)
                value = -depth
            else:
                value = float(dist[j])
            if best is None or value < best[0]:
                best = (value, "obstacle", j)

    # boundary
    inside = idx.workspace.contains(fp)
    if inside:
        b_value = float(fp.distance(idx.workspace_boundary))
    else:
        b_depth, b_qs = _escape_point(q, workspace_free_positions(scene, theta), inside=False)
        b_value = -b_depth
    if best is None or b_value < best[0]:
        best = (b_value, "boundary", -1)

    value, kind, j = best
    if kind == "obstacle":
        env = scene.obstacles[j]
        if j in cache:
            _, qs = cache[j]
        else:
            qs = None
    else:
        env = idx.workspace_boundary
        qs = None if inside else b_qs
    if qs is None:  # apart: closest points
        line = np.asarray(shapely.shortest_line(fp, env).coords)
        pv, pe = line[0], line[1]
    elif not np.all(np.isfinite(qs)):
        pv = pe = np.full(2, np.nan)
    else:  # penetrating: touch point after the escape translation d = qs - q
        d = qs - q
        moved = footprint(vehicle, (qs[0], qs[1], theta))
        pe = np.asarray(shapely.shortest_line(moved, env).coords)[1]
        pv = pe - d
    index = j if kind == "obstacle" else _nearest_edge(scene, pe)
    return Clearance(float(value), kind, index, np.asarray(pv, dtype=float), np.asarray(pe, dtype=float))


# -- batched -------------------------------------------------------------------------------------
def _convex_depths(corners: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Exact penetration depths of footprints ``(K, 4, 2)`` into one convex polygon ``(n, 2)``
    (all pairs assumed intersecting): separating-axis overlaps over the edge normals of both
    shapes, which are the facet normals of the convex C-obstacle ``O (+) -F``; the minimum slack
    over them is the distance from the reference point to its boundary."""
    e_obs = np.roll(vertices, -1, axis=0) - vertices  # (n, 2)
    n_obs = np.stack([e_obs[:, 1], -e_obs[:, 0]], axis=-1)
    length = np.linalg.norm(n_obs, axis=-1)
    keep = length > 0.0  # a repeated vertex has no edge normal (it would be 0/0 = nan)
    n_obs = n_obs[keep] / length[keep, None]
    e_fp = corners[:, [1, 3], :] - corners[:, [0, 0], :]  # the two edge directions, (K, 2, 2)
    n_fp = np.stack([e_fp[..., 1], -e_fp[..., 0]], axis=-1)
    n_fp /= np.linalg.norm(n_fp, axis=-1, keepdims=True)
    normals = np.concatenate([np.broadcast_to(n_obs, (len(corners), *n_obs.shape)), n_fp], axis=1)
    normals = np.concatenate([normals, -normals], axis=1)  # (K, A, 2), both orientations
    proj_obs = np.einsum("kad,nd->kan", normals, vertices).max(axis=-1)
    proj_fp = np.einsum("kad,kcd->kac", normals, corners).min(axis=-1)
    return np.maximum(proj_obs - proj_fp, 0.0).min(axis=-1)


def clearance_matrix(scene: Scene, poses) -> np.ndarray:
    """Per-constraint signed clearances ``(N, M + 1)`` [m] for poses ``(N, 3)``: columns are the
    obstacles in scene order, then the workspace boundary (see module docstring for the signs).

    Distances are vectorised shapely 2 calls; intersecting pairs (found with the scene STRtree)
    get their exact depth: separating axes for convex obstacles, the C-obstacle boundary
    (one construction per obstacle and distinct heading) for nonconvex ones and for the boundary.
    """
    p = np.atleast_2d(np.asarray(poses, dtype=float))
    idx = scene_index(scene)
    vehicle = scene.vehicle
    n, m = len(p), len(idx.obstacles)
    out = np.empty((n, m + 1))
    if n == 0:
        return out
    fps = footprints(vehicle, p)
    if m:
        out[:, :m] = shapely.distance(fps[:, None], idx.obstacles[None, :])
        pi, oj = idx.tree.query(fps, predicate="intersects")
        if len(pi):
            corners = footprint_corners(vehicle, p[pi])
            for j in np.unique(oj):
                sel = oj == j
                rows = pi[sel]
                if idx.convex[j]:
                    out[rows, j] = -_convex_depths(corners[sel], idx.obstacle_vertices[j])
                    continue
                cos: dict[float, object] = {}
                for r in rows:
                    th = float(p[r, 2])
                    if th not in cos:
                        cos[th] = obstacle_cobstacle(scene.obstacles[j], vehicle, th).boundary
                    out[r, j] = -shapely.distance(Point(p[r, :2]), cos[th])
    inside = shapely.contains(idx.workspace, fps)
    out[inside, m] = shapely.distance(fps[inside], idx.workspace_boundary)
    free_w: dict[float, object] = {}
    for r in np.flatnonzero(~inside):
        th = float(p[r, 2])
        if th not in free_w:
            free_w[th] = workspace_free_positions(scene, th)
        region = free_w[th]
        out[r, m] = -(math.inf if region.is_empty else shapely.distance(Point(p[r, :2]), region))
    return out


def clearances(scene: Scene, poses) -> np.ndarray:
    """Binding signed clearance per pose, ``(N,)`` [m] (row minimum of :func:`clearance_matrix`)."""
    return clearance_matrix(scene, poses).min(axis=1)
