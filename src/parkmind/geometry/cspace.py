"""Membership in C_free (eq. 1), translational C-obstacles and the clearance radius rho (eq. 3).

Conventions (the same as :meth:`Scene.pose_violations`):

* W and every obstacle O_j are closed sets. A pose p is in C_free iff ``W.contains(F(p))`` and
  ``F(p)`` intersects no obstacle: touching an obstacle is a collision, touching the workspace
  boundary from inside is not.
* ``F_theta = R(theta) B`` is the footprint relative to the reference point (B = the body-frame
  rectangle of :func:`body_corners`), so ``F(x, y, theta) = (x, y) + F_theta``. The reference point
  lies in F_theta (``0 <= rear_overhang < length``).
* The translational C-obstacle of O_j at heading theta is ``CO_j(theta) = O_j (+) (-F_theta)``
  (Minkowski sum): exactly the reference positions q with ``(q + F_theta) n O_j != {}``. For q
  outside it, ``dist(q, CO_j) = dist(F(q), O_j)``; for q inside, ``dist(q, boundary CO_j)`` is the
  penetration depth (minimum translation, heading fixed, that makes the pair touch-free).
* Workspace: the reference positions with ``F(q)`` inside W are
  ``W \\ U_e conv(e (+) -F_theta)`` over the edges e of the boundary of W (up to the boundary, which
  has measure zero); its complement is the "outside-W C-obstacle".

Minkowski sums of a simple, possibly nonconvex polygon P with the convex -F_theta use
``P (+) R = (P + r0) u U_edges conv(e (+) R)`` for any r0 in R: a point x = p + r with
x - r0 outside P has the path x - r(t), r(t) from r0 to r inside R, crossing the boundary of P.
All of it is vectorised shapely 2 (``multipoints`` -> ``convex_hull`` -> ``union_all``).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point, Polygon, box

from parkmind.geometry.footprint import body_corners, footprint, footprints
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import VehicleParams

CONVEX_RTOL = 1e-9  # [-] relative area gap below which a polygon counts as convex
FRAME_MARGIN = 1.0  # [m] extra margin of the frame that bounds the unrestricted outside-W C-obstacle
REGION_EPS = 1e-9  # [m] slack when selecting the obstacles and edges that can reach a region


# -- per-scene cache ------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SceneIndex:
    """Prepared geometry of one scene, built once and cached (weakly) per :class:`Scene` object.

    ``edges`` are all boundary edges of W (exterior ring, then any interior rings), ``(E, 2, 2)``;
    ``edge_lines`` the same as shapely LineStrings; ``convex[j]`` whether obstacle j is convex.
    """

    workspace: Polygon  # prepared copy of scene.workspace
    workspace_boundary: object  # LinearRing or MultiLineString of W's rings
    workspace_convex: bool
    edges: np.ndarray  # (E, 2, 2) [m]
    edge_lines: np.ndarray  # (E,) LineString
    obstacles: np.ndarray  # (M,) prepared Polygon copies
    obstacle_vertices: tuple[np.ndarray, ...]  # (n_j, 2) [m], open rings (exterior only)
    convex: np.ndarray  # (M,) bool
    tree: shapely.STRtree | None


_INDEX: "weakref.WeakKeyDictionary[Scene, SceneIndex]" = weakref.WeakKeyDictionary()


def _copy(geom):
    return shapely.from_wkb(shapely.to_wkb(geom))


def _is_convex(poly: Polygon) -> bool:
    return not list(poly.interiors) and poly.convex_hull.area - poly.area <= CONVEX_RTOL * poly.area


def _ring_edges(poly: Polygon) -> np.ndarray:
    """All edges of all rings of ``poly`` as ``(E, 2, 2)``."""
    out = []
    for ring in [poly.exterior, *poly.interiors]:
        c = np.asarray(ring.coords)[:, :2]
        out.append(np.stack([c[:-1], c[1:]], axis=1))
    return np.concatenate(out, axis=0)


def scene_index(scene: Scene) -> SceneIndex:
    """The cached :class:`SceneIndex` of ``scene`` (built on first use)."""
    idx = _INDEX.get(scene)
    if idx is None:
        ws = _copy(scene.workspace)
        shapely.prepare(ws)
        obstacles = np.array([_copy(o) for o in scene.obstacles], dtype=object)
        shapely.prepare(obstacles)
        edges = _ring_edges(scene.workspace)
        idx = SceneIndex(
            workspace=ws,
            workspace_boundary=scene.workspace.boundary,
            workspace_convex=_is_convex(scene.workspace),
            edges=edges,
            edge_lines=shapely.linestrings(edges),
            obstacles=obstacles,
            obstacle_vertices=tuple(np.asarray(o.exterior.coords)[:-1, :2] for o in scene.obstacles),
            convex=np.array([_is_convex(o) for o in scene.obstacles], dtype=bool),
            tree=shapely.STRtree(obstacles) if len(obstacles) else None,
        )
        _INDEX[scene] = idx
    return idx


def as_pose_array(pose) -> np.ndarray:
    """A :class:`Pose` or any 3-sequence as a float array ``[x, y, theta]``."""
    return np.asarray(pose.as_array() if isinstance(pose, Pose) else pose, dtype=float).reshape(3)


# -- membership in C_free -------------------------------------------------------------------------
def in_cfree(scene: Scene, pose) -> bool:
    """Whether ``F(pose)`` lies in W and touches no obstacle (eq. 1, closed sets)."""
    idx = scene_index(scene)
    fp = footprint(scene.vehicle, as_pose_array(pose))
    if not idx.workspace.contains(fp):
        return False
    if idx.tree is None:
        return True
    return len(idx.tree.query(fp, predicate="intersects")) == 0


def in_cfree_many(scene: Scene, poses) -> np.ndarray:
    """:func:`in_cfree` for ``(N, 3)`` poses -> ``(N,)`` bool (vectorised, STRtree-filtered)."""
    p = np.atleast_2d(np.asarray(poses, dtype=float))
    idx = scene_index(scene)
    fps = footprints(scene.vehicle, p)
    ok = shapely.contains(idx.workspace, fps)
    if idx.tree is not None and len(p):
        hit = idx.tree.query(fps, predicate="intersects")[0]
        ok[hit] = False
    return ok


# -- Minkowski sums and C-obstacles ---------------------------------------------------------------
def footprint_offsets(vehicle: VehicleParams, theta: float) -> np.ndarray:
    """Corners of F_theta relative to the reference point, ``(4, 2)`` [m] (counter-clockwise)."""
    c, s = math.cos(theta), math.sin(theta)
    return body_corners(vehicle) @ np.array([[c, s], [-s, c]])


def edge_bands(edges: np.ndarray, convex_vertices: np.ndarray) -> np.ndarray:
    """``conv(e (+) R)`` for every edge ``(E, 2, 2)`` and convex R given by its vertices ``(K, 2)``
    -> ``(E,)`` convex polygons."""
    if len(edges) == 0:
        return np.empty(0, dtype=object)
    pts = edges[:, :, None, :] + convex_vertices[None, None, :, :]
    return shapely.convex_hull(shapely.multipoints(pts.reshape(len(edges), -1, 2)))


def minkowski_sum(polygon: Polygon, convex_vertices: np.ndarray):
    """``polygon (+) conv(convex_vertices)`` for a simple (possibly nonconvex, possibly holed)
    polygon, exactly (up to floating point)."""
    r = np.asarray(convex_vertices, dtype=float)
    if _is_convex(polygon):
        v = np.asarray(polygon.exterior.coords)[:-1, :2]
        return shapely.convex_hull(shapely.multipoints((v[:, None, :] + r[None, :, :]).reshape(-1, 2)))
    bands = edge_bands(_ring_edges(polygon), r)
    shifted = shapely.transform(polygon, lambda xy: xy + r[0])
    return shapely.union_all(np.append(bands, shifted))


def obstacle_cobstacle(obstacle: Polygon, vehicle: VehicleParams, theta: float):
    """``CO(theta) = obstacle (+) (-F_theta)``: reference positions whose footprint meets the obstacle."""
    return minkowski_sum(obstacle, -footprint_offsets(vehicle, theta))


def workspace_free_positions(scene: Scene, theta: float, region=None):
    """Reference positions whose footprint at heading ``theta`` lies inside W (W eroded by
    F_theta), optionally intersected with ``region`` (any shapely geometry).

    Convex W: ``W (-) F = n_i (W - f_i)`` over the corners f_i of F_theta. General W:
    ``W \\ U_e conv(e (+) -F_theta)`` over the boundary edges e that can reach ``region``.
    May be empty (the vehicle fits nowhere at this heading) or a MultiPolygon.
    """
    idx = scene_index(scene)
    offsets = footprint_offsets(scene.vehicle, theta)
    ws = scene.workspace if region is None else scene.workspace.intersection(region)
    if ws.is_empty:
        return ws
    if idx.workspace_convex:
        parts = [shapely.transform(scene.workspace, lambda xy, f=f: xy - f) for f in offsets]
        out = ws
        for part in parts:
            out = out.intersection(part)
        return out
    edges = idx.edges
    if region is not None:
        near = shapely.distance(idx.edge_lines, region) <= scene.vehicle.circumradius + REGION_EPS
        edges = edges[near]
    if len(edges) == 0:
        return ws
    return ws.difference(shapely.union_all(edge_bands(edges, -offsets)))


def translational_cobstacle(scene: Scene, theta: float, region=None):
    """The translational C-obstacle ``CO(theta) = U_j (O_j (+) -F_theta) u (outside-W C-obstacle)``:
    the reference positions (x, y) at which the footprint at heading ``theta`` collides (closed
    set, touching included) -- restricted to ``region`` (a shapely geometry, e.g. a box or disc
    around a pose) if given, else to the frame ``W.bounds`` grown by the vehicle circumradius +
    ``FRAME_MARGIN`` (the outside-W part is unbounded). Only obstacles and edges within a
    circumradius of ``region`` are processed, which makes small regions fast. (For a nonconvex W
    the positions where the footprint touches the boundary of W from inside -- allowed in C_free
    -- lie on the boundary of the result; distances are unaffected.)
    """
    idx = scene_index(scene)
    v = scene.vehicle
    if region is None:
        minx, miny, maxx, maxy = scene.workspace.bounds
        g = v.circumradius + FRAME_MARGIN
        frame = box(minx - g, miny - g, maxx + g, maxy + g)
    else:
        frame = region
    neg = -footprint_offsets(v, theta)
    parts = [frame.difference(workspace_free_positions(scene, theta, region))]
    if len(idx.obstacles):
        sel = np.arange(len(idx.obstacles))
        if region is not None:
            sel = sel[shapely.distance(idx.obstacles, region) <= v.circumradius + REGION_EPS]
        for j in sel:
            co = minkowski_sum(scene.obstacles[j], neg)
            parts.append(co if region is None else co.intersection(region))
    return shapely.union_all(parts)


# -- clearance radius rho (eq. 3) -----------------------------------------------------------------
def clearance_radius(scene: Scene, pose, rho_cap: float = 1.0) -> float:
    """Clearance radius rho of eq. (3) [m]: the largest radius (<= ``rho_cap``) such that every
    translation d with ``|d| <= rho`` keeps the footprint at the fixed heading in C_free; 0 if the
    pose itself is not in C_free.

    Computed exactly as ``min(rho_cap, dist((x, y), CO(theta)))`` with CO restricted to the box
    of half-side ``rho_cap`` around (x, y) (which contains the disc of radius ``rho_cap``).
    """
    if not (isinstance(rho_cap, (int, float)) and math.isfinite(rho_cap) and rho_cap >= 0.0):
        raise ValueError(f"rho_cap must be a finite number >= 0 [m], got {rho_cap!r}")
    x, y, theta = as_pose_array(pose)
    if not in_cfree(scene, (x, y, theta)):
        return 0.0
    if rho_cap == 0.0:
        return 0.0
    region = box(x - rho_cap, y - rho_cap, x + rho_cap, y + rho_cap)
    co = translational_cobstacle(scene, theta, region)
    if co.is_empty:
        return float(rho_cap)
    return float(min(rho_cap, Point(x, y).distance(co)))
