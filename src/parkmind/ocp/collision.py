"""Full-footprint collision avoidance by separating hyperplanes (paper eq. 8, ``s_{t,c} >= d_safe``).

The environment is split into convex pieces: every obstacle decomposed exactly
(:func:`parkmind.geometry.convex.convex_decomposition`) and the outside of the workspace as convex
pieces of ``B \\ W`` (:func:`parkmind.geometry.convex.workspace_exterior_pieces`). For one knot and
one piece with vertices ``v_m`` the constraint is, with decision variables ``phi`` (normal angle),
``b`` (offset) and slack ``s >= 0``::

    n = (cos phi, sin phi)
    n . c_k(x) >= b + margin - s     for the 4 footprint corners c_k
    n . v_m    <= b                  for every piece vertex

By the separating-axis theorem, for two convex polygons ``max_{|n|=1} (min_k n.c_k - max_m n.v_m)``
is their Euclidean distance when they are disjoint (and minus the minimal overlap when they are
not), so with ``s = 0`` the constraint admits a pose **iff** ``dist(F(x), piece) >= margin``: no
conservatism beyond the margin, anywhere on the outline. A unit normal (angle ``phi``) rather than
``|n| <= 1`` keeps the slack equal to the overlap depth, so a colliding guess is pushed outwards.

The OCP applies each interval's hyperplane to the corners of *both* end knots (so it clears their
convex hull, which contains the swept footprint up to a small excursion, :func:`excursion_bound`:
the arc sagitta at constant steering, docs/ocp.md).
That guarantee holds only where the slack is zero and for the pieces the knot included:
:func:`interval_violations` checks it after the solve, exactly and against every obstacle and
the boundary (:func:`interval_clearance`), instead of trusting the NLP's slack.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import casadi as ca
import numpy as np
import shapely
from shapely.geometry import Polygon

from parkmind.geometry.convex import convex_decomposition, workspace_exterior_pieces
from parkmind.geometry.footprint import body_corners, footprint_corners
from parkmind.kinematics import model_for
from parkmind.ocp.result import Violation

PieceKind = Literal["obstacle", "boundary"]
EXTERIOR_PAD_EXTRA = 1.0  # [m] pad of B beyond the vehicle circumradius (B \ W exterior pieces)


@dataclass(frozen=True, eq=False)
class ConvexPiece:
    """A convex part of the environment that the footprint must stay clear of.

    ``kind == "obstacle"``: part of ``scene.obstacles[source]``; ``kind == "boundary"``: part of
    the outside of the workspace, touching the workspace boundary edges ``edges`` (edge ``i`` runs
    from workspace vertex ``i`` to ``i + 1``).
    """

    vertices: np.ndarray  # (M, 2) counter-clockwise [m], local frame
    kind: PieceKind
    source: int  # obstacle index, or -1 for boundary pieces
    edges: tuple[int, ...] = ()
    polygon: Polygon | None = None

    @property
    def label(self) -> str:
        if self.kind == "obstacle":
            return f"obstacles[{self.source}]"
        return "workspace boundary" + (f" edges {list(self.edges)}" if self.edges else " (corner region)")


_PIECES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def environment_pieces(scene) -> tuple[ConvexPiece, ...]:
    """All convex pieces of a scene (obstacles first, then the workspace exterior); cached per scene."""
    cached = _PIECES.get(scene)
    if cached is not None:
        return cached
    pieces: list[ConvexPiece] = []
    for i, obstacle in enumerate(scene.obstacles):
        for part in convex_decomposition(obstacle):
            pieces.append(ConvexPiece(np.asarray(part.exterior.coords[:-1]), "obstacle", i, (), part))
    pad = scene.vehicle.circumradius + EXTERIOR_PAD_EXTRA
    for bp in workspace_exterior_pieces(scene.workspace, pad):
        pieces.append(ConvexPiece(np.asarray(bp.polygon.exterior.coords[:-1]), "boundary", -1, bp.edges, bp.polygon))
    result = tuple(pieces)
    _PIECES[scene] = result
    return result


# -- the constraint, shared by the OCP, the tests and the conservatism benchmark --------------------
def footprint_corner_expr(state, corners_body, lib=ca):
    """World-frame corners of the footprint for a symbolic (or numeric) state: list of 4 ``(cx, cy)``.

    ``corners_body`` is indexable as ``corners_body[k][0|1]`` (numbers or symbols), body frame."""
    x, y, th = state[0], state[1], state[2]
    c, s = lib.cos(th), lib.sin(th)
    return [(x + c * bc[0] - s * bc[1], y + s * bc[0] + c * bc[1]) for bc in corners_body]


def separation_rows(corners, phi, b, slack, margin, vertices, lib=ca) -> list:
    """Constraint rows (each must be ``>= 0``) for one footprint/piece pair, see module docstring.

    ``corners``: 4 world corners ``(cx, cy)``; ``vertices``: sequence of ``(vx, vy)``."""
    nx, ny = lib.cos(phi), lib.sin(phi)
    rows = [nx * cx + ny * cy - b - margin + slack for cx, cy in corners]
    rows += [b - (nx * vx + ny * vy) for vx, vy in vertices]
    return rows


def sat_separation(corners: np.ndarray, vertices: np.ndarray) -> tuple[float, float]:
    """Best separation over the edge normals of both convex polygons: ``(value [m], angle [rad])``.

    Exact signed separation (distance, or minus the overlap depth) unless the closest features
    of two disjoint polygons are two vertices, in which case it is a lower bound."""
    best, best_phi = -math.inf, 0.0
    for poly_a, _poly_b, sign in ((vertices, corners, 1.0), (corners, vertices, -1.0)):
        # outward normals of poly_a's edges point towards poly_b when separating
        e = np.roll(poly_a, -1, axis=0) - poly_a
        normals = sign * np.column_stack([e[:, 1], -e[:, 0]])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        sep = np.min(corners @ normals.T, axis=0) - np.max(vertices @ normals.T, axis=0)
        k = int(np.argmax(sep))
        if sep[k] > best:
            best, best_phi = float(sep[k]), math.atan2(normals[k, 1], normals[k, 0])
    return best, best_phi


def hyperplane_warm_start(corners: np.ndarray, pieces, margin: float, prev_corners: np.ndarray | None = None):
    """Warm start ``(phi, b, slack)`` arrays ``(K, P)`` for knot corners ``(K, 4, 2)`` and
    ``pieces[k][j]``, the ``P`` pieces assigned to knot ``k``; with ``prev_corners`` (the previous
    knots' corners, same shape) the hyperplane separates the convex hull of both footprints.

    The normal is the better of the SAT axis and the direction of the shortest line from the
    piece to the footprint (hull); ``b`` touches the piece; ``slack`` makes the rows feasible."""
    k_count, p_count = len(pieces), len(pieces[0]) if len(pieces) else 0
    phi = np.zeros((k_count, p_count))
    b = np.zeros((k_count, p_count))
    if prev_corners is not None:
        hulls = shapely.convex_hull(shapely.multipoints(np.concatenate([corners, prev_corners], axis=1)))
        shapes = [np.asarray(shapely.get_coordinates(h))[:-1] if h.geom_type == "Polygon" else corners[k]
                  for k, h in enumerate(hulls)]
        shapes = [sh if shapely.is_ccw(shapely.linearrings(sh)) else sh[::-1] for sh in shapes]
        fps = np.array([shapely.polygons(sh) for sh in shapes], dtype=object)
        all_pts = np.concatenate([corners, prev_corners], axis=1)
    else:
        shapes = list(corners)
        fps = shapely.polygons(corners)
        all_pts = corners
    polys = np.array([[pc.polygon for pc in row] for row in pieces], dtype=object).reshape(k_count, p_count)
    lines = shapely.shortest_line(fps[:, None], polys)
    dist = shapely.length(lines)
    ends = shapely.get_coordinates(lines.ravel()).reshape(k_count, p_count, 2, 2)
    for k in range(k_count):
        ck = shapes[k]
        for j in range(p_count):
            verts = pieces[k][j].vertices
            sep, ang = sat_separation(ck, verts)
            if dist[k, j] > 1e-9:
                (ax, ay), (bx, by) = ends[k, j]
                ang_line = math.atan2(ay - by, ax - bx)  # piece -> footprint
                n = np.array([math.cos(ang_line), math.sin(ang_line)])
                sep_line = float(np.min(ck @ n) - np.max(verts @ n))
                if sep_line > sep:
                    sep, ang = sep_line, ang_line
            phi[k, j] = ang
            b[k, j] = float(np.max(verts @ np.array([math.cos(ang), math.sin(ang)])))
    proj = np.einsum("kcd,kjd->kjc", all_pts, _normals(phi)).min(axis=2)
    slack = np.maximum(0.0, margin + b - proj)
    return phi, b, slack


def select_per_knot(pieces, corners: np.ndarray, margin: float, window: int) -> list[list[int]]:
    """For each knot ``k`` of footprint corners ``(K, 4, 2)``: indices of ``pieces`` within
    ``margin`` [m] of a footprint at knots ``k - window .. k + window``, nearest first."""
    if not len(pieces):
        return [[] for _ in range(len(corners))]
    fps = shapely.polygons(corners)
    polys = np.array([p.polygon for p in pieces], dtype=object)
    dist = shapely.distance(fps[:, None], polys[None, :])  # (K, n)
    k_count = len(corners)
    out = []
    for k in range(k_count):
        lo, hi = max(0, k - window), min(k_count, k + window + 1)
        d = dist[lo:hi].min(axis=0)
        idx = np.flatnonzero(d <= margin)
        out.append([int(i) for i in idx[np.argsort(d[idx], kind="stable")]])
    return out


def _normals(phi: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(phi), np.sin(phi)], axis=-1)


# -- exact admissibility test of one pose against one piece (tests, benchmark) ---------------------
@lru_cache(maxsize=16)
def _separation_solver(n_vertices: int):
    phi, b, t = ca.SX.sym("phi"), ca.SX.sym("b"), ca.SX.sym("t")
    pose = ca.SX.sym("pose", 3)
    cb = ca.SX.sym("cb", 4, 2)
    verts = ca.SX.sym("v", n_vertices, 2)
    corners = footprint_corner_expr(pose, [(cb[k, 0], cb[k, 1]) for k in range(4)])
    rows = separation_rows(corners, phi, b, 0.0, t, [(verts[m, 0], verts[m, 1]) for m in range(n_vertices)])
    nlp = {"x": ca.vertcat(phi, b, t), "p": ca.vertcat(pose, ca.vec(cb), ca.vec(verts)), "f": -t, "g": ca.vertcat(*rows)}
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-10}
    return ca.nlpsol("separation", "ipopt", nlp, opts)


def max_separation(vehicle, pose, vertices, *, starts: int = 8) -> float:
    """Largest ``t`` such that the OCP's separation rows (:func:`separation_rows`, margin ``t``,
    slack 0) are satisfiable for this pose and convex piece: the clearance the constraint set
    certifies [m]. Solved with IPOPT from ``starts`` normal angles plus the SAT axis."""
    verts = np.asarray(vertices, dtype=float)
    corners = np.asarray(footprint_corner_expr(np.asarray(pose, dtype=float), body_corners(vehicle), lib=np))
    sat, sat_phi = sat_separation(corners, verts)
    solver = _separation_solver(len(verts))
    p = np.concatenate([np.asarray(pose, dtype=float), body_corners(vehicle).T.ravel(), verts.T.ravel()])
    best = -math.inf
    for phi0 in [sat_phi] + [2.0 * math.pi * i / starts for i in range(starts)]:
        n0 = np.array([math.cos(phi0), math.sin(phi0)])
        b0 = float(np.max(verts @ n0))
        t0 = float(np.min(corners @ n0)) - b0
        sol = solver(x0=[phi0, b0, t0], p=p, lbg=0.0, ubg=np.inf)
        phi = float(np.asarray(sol["x"]).ravel()[0])
        n = np.array([math.cos(phi), math.sin(phi)])
        # re-evaluate numerically: the certificate is the separation along the solver's normal
        # (with b = max_m n.v_m every vertex row holds and the corner rows hold with this margin)
        best = max(best, float(np.min(corners @ n) - np.max(verts @ n)))
    return best


# -- exact post-solve check of the interval rows ----------------------------------------------------
HULL_OVERLAP_FLOOR = 1e-9  # [m] smallest reported overlap of a hull that intersects a target


def interval_hulls(vehicle, poses) -> np.ndarray:
    """Convex hulls ``(N,)`` (shapely polygons) of the footprints at knots ``t - 1`` and ``t`` for
    ``t = 1..N`` of ``poses`` ``(N + 1, 3)``: the region each interval's hyperplanes must clear."""
    corners = footprint_corners(vehicle, np.asarray(poses, dtype=float)[:, :3])
    pts = np.concatenate([corners[:-1], corners[1:]], axis=1)  # (N, 8, 2)
    return shapely.convex_hull(shapely.multipoints(pts))


def _overlap(hull, region, outside: bool) -> float:
    """Depth proxy [m] > 0 of the overlap of ``hull`` with ``region`` (``outside``: with the
    complement of ``region``): the deepest hull vertex in it, or region vertex inside the hull,
    measured to the other shape's boundary (a lower bound of the penetration depth)."""
    hv = shapely.points(np.asarray(shapely.get_coordinates(hull)))
    inside = ~shapely.covered_by(hv, region) if outside else shapely.covered_by(hv, region)
    best = float(np.max(shapely.distance(hv[inside], region.exterior), initial=0.0))
    rv = shapely.points(np.asarray(shapely.get_coordinates(region.exterior)))
    rin = shapely.contains(hull, rv)
    best = max(best, float(np.max(shapely.distance(rv[rin], hull.exterior), initial=0.0)))
    return max(best, HULL_OVERLAP_FLOOR)


def interval_clearance(scene, poses) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Signed clearance of every interval hull (:func:`interval_hulls`) to every obstacle and to
    the workspace boundary: ``(obstacle (N, M), boundary (N,), boundary_edge (N,))`` [m].

    Positive values are exact distances (to the boundary of W while the hull lies inside W);
    an overlap gives minus a depth proxy (:func:`_overlap`), so ``<= 0`` iff the hull touches or
    overlaps. ``boundary_edge`` is the workspace edge nearest to the hull."""
    hulls = interval_hulls(scene.vehicle, poses)
    n = len(hulls)
    obstacles = np.array(scene.obstacles, dtype=object)
    obst = np.zeros((n, len(obstacles)))
    if len(obstacles):
        obst = shapely.distance(hulls[:, None], obstacles[None, :])
        for t, j in zip(*np.nonzero(shapely.intersects(hulls[:, None], obstacles[None, :]))):
            obst[t, j] = -_overlap(hulls[t], obstacles[j], outside=False)
    W = scene.workspace
    ring = np.asarray(W.exterior.coords)
    edges = shapely.linestrings(np.stack([ring[:-1], ring[1:]], axis=1))
    edge = np.argmin(shapely.distance(hulls[:, None], edges[None, :]), axis=1).astype(int)
    bound = shapely.distance(hulls, W.exterior)
    for t in np.flatnonzero(~shapely.covered_by(hulls, W)):
        bound[t] = -_overlap(hulls[t], W, outside=True)
    return obst, bound, edge


def excursion_bound(vehicle, X, U, dt: float) -> np.ndarray:
    """Upper bound ``(N,)`` [m] on how far the swept footprint of each knot interval leaves the
    convex hull of its two end footprints (:func:`interval_hulls`), under the interval's constant
    controls: the vehicle's kinematic model's bound (``KinematicModel.excursion_bound``; for the
    car the bicycle argument of :class:`parkmind.kinematics.Bicycle`)."""
    return model_for(vehicle).excursion_bound(vehicle, X, U, dt)


def interval_violations(scene, X, required, times=None, U=None, dt: float | None = None) -> list[Violation]:
    """The interval rows of the OCP checked exactly: per obstacle and per boundary edge the worst
    interval whose hull (:func:`interval_hulls` of the poses ``X[:, :3]``, knots ``0..N``) is
    closer than needed. ``required`` [m] is per obstacle, then the boundary, shape ``(M + 1,)``,
    as for the knots; with the states ``X (N + 1, nx)``, controls ``U (N, nu)`` and ``dt`` [s]
    the need of interval ``t`` is at least its :func:`excursion_bound` as well. ``step`` of a
    violation is the interval's end knot ``t``; ``times`` ``(N + 1,)`` are the knot times [s].

    A solution passes iff every hull keeps the need: then every separating hyperplane of the OCP
    holds without slack for every piece (selected or not), and the swept footprint between the
    knots, which leaves the hull by less than the excursion bound, is clear. A slack in use, or
    an obstacle the knots' piece selection missed, shows up here even where the knots themselves
    keep ``d_safe``."""
    X = np.asarray(X, dtype=float)
    if len(X) < 2:
        return []
    required = np.broadcast_to(np.asarray(required, dtype=float), (len(scene.obstacles) + 1,))
    times = np.full(len(X), np.nan) if times is None else np.asarray(times, dtype=float)
    poses = X[:, :3]
    excursion = np.zeros(len(X) - 1)
    if U is not None and dt is not None and X.shape[1] >= 5:
        excursion = excursion_bound(scene.vehicle, X, U, float(dt))
    obst, bound, edge = interval_clearance(scene, poses)
    out: list[Violation] = []

    def add(kind, req: float, t: int, c: float, label: str, **kw):
        need = max(req, float(excursion[t]))
        state = "overlaps" if c <= 0.0 else f"comes within {c:.3f} m of"
        why = (f"the motion between the knots may leave the hull by up to {excursion[t]:.3f} m" if excursion[t] > req
               else "the interval's separating hyperplane needs slack, the motion between the knots is not certified")
        out.append(Violation(
            kind, need - c, "m", t + 1, float(times[t + 1]), tuple(float(v) for v in poses[t + 1]), clearance=c,
            detail=f"the convex hull of the footprints at knots {t} and {t + 1} {state} {label} (required "
                   f"{max(need, 0.0):.3f} m): {why}", **kw))

    for j in range(obst.shape[1]):
        short = np.maximum(required[j], excursion) - obst[:, j]
        t = int(np.argmax(short))
        if short[t] > 0.0:
            add("obstacle", float(required[j]), t, float(obst[t, j]), f"obstacles[{j}]", obstacle=j)
    short_b = np.maximum(required[-1], excursion) - bound
    for e in np.unique(edge):
        short = np.where(edge == e, short_b, -np.inf)
        t = int(np.argmax(short))
        if short[t] > 0.0:
            add("boundary", float(required[-1]), t, float(bound[t]), f"workspace boundary edge {int(e)}", edge=int(e))
    return out
