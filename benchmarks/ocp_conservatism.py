"""Conservatism of the OCP's collision constraint, measured all round the vehicle outline.

For test obstacles placed around the footprint -- a flat face, a sharp vertex, and the reflex
corner of a nonconvex workspace wall -- at outline points on the sides, the bumpers and the
corners, we find by bisection the smallest true gap ``g*`` that the constraint set of the OCP
(``parkmind.ocp.collision.separation_rows``: some unit normal and offset satisfy every row,
slack 0) admits with margin ``d_safe``. Conservatism = ``g* - d_safe`` [m]: 0 is exact, > 0
demands more room than needed, < 0 would admit a pose closer than ``d_safe`` (unsafe).

For comparison the same numbers for two common simplifications (exact point-to-polygon
distances on a 1 mm gap grid): ``k``-disc covers of the rectangle (disc centres >= radius +
d_safe from the obstacle) and corner-only checks (the 4 corners >= d_safe from the obstacle).

Usage::

    .venv/bin/python benchmarks/ocp_conservatism.py [--vehicle sedan] [--points 48] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
import shapely
from shapely.geometry import Polygon, box
from shapely.ops import unary_union

from parkmind.geometry.footprint import body_corners, footprints
from parkmind.ocp import SegmentOptions
from parkmind.ocp.collision import environment_pieces, max_separation
from parkmind.ocp.model import simulate
from parkmind.ocp.segment import MAX_STEP_CAP
from parkmind.scene import Scene, vehicle_preset

D_SAFE = 0.05  # [m]
POSE = np.array([0.0, 0.0, 0.37])  # [m, m, rad] a generic heading (no axis-aligned luck)
G_HI = 0.4  # [m] bisection bracket
TOL = 1e-6  # [m] bisection resolution
CORNER_SEARCH = 1.0  # [m] deepest penetration tried for the simplified models
G_HI_SIMPLE = 2.0  # [m] largest gap tried for the simplified models
GRID = 1e-3  # [m] gap grid of the simplified models


def outline_points(vehicle, n: int):
    """``n`` points spread over the body-frame outline plus the 4 corners: (point, outward
    direction, region). Corner directions are the bisector of the two side normals."""
    rear, front, hw = -vehicle.rear_overhang, vehicle.length - vehicle.rear_overhang, vehicle.half_width
    perim = 2 * (front - rear) + 4 * hw
    out = []
    for u in np.linspace(0.0, perim, n, endpoint=False) + perim / (2 * n):
        if u < front - rear:
            out.append(((rear + u, -hw), (0.0, -1.0), "right side"))
            continue
        u -= front - rear
        if u < 2 * hw:
            out.append(((front, -hw + u), (1.0, 0.0), "front bumper"))
            continue
        u -= 2 * hw
        if u < front - rear:
            out.append(((front - u, hw), (0.0, 1.0), "left side"))
            continue
        u -= front - rear
        out.append(((rear, hw - u), (-1.0, 0.0), "rear bumper"))
    for (cx, cy) in body_corners(vehicle):
        d = np.array([np.sign(cx - 0.5 * (front + rear)), np.sign(cy)]) / math.sqrt(2.0)
        out.append(((cx, cy), tuple(d), "corner"))
    return [(np.array(p, dtype=float), np.array(d, dtype=float), r) for p, d, r in out]


def to_world(pts):
    c, s = math.cos(POSE[2]), math.sin(POSE[2])
    pts = np.atleast_2d(pts)
    return np.column_stack([POSE[0] + c * pts[:, 0] - s * pts[:, 1], POSE[1] + s * pts[:, 0] + c * pts[:, 1]])


def face_obstacle(p, d, g):
    """A 1 x 0.6 m box whose near face is perpendicular to ``d`` at distance ``g`` beyond ``p``."""
    t = np.array([-d[1], d[0]])
    a = p + g * d
    return to_world(np.array([a - 0.3 * t, a + 0.3 * t, a + 0.3 * t + d, a - 0.3 * t + d]))


def vertex_obstacle(p, d, g, half_angle=math.radians(10.0)):
    """A thin triangle with its tip at distance ``g`` beyond ``p``, opening away along ``d``."""
    tip = p + g * d
    rot = lambda a: np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])  # noqa: E731
    return to_world(np.array([tip, tip + rot(half_angle) @ d, tip + rot(-half_angle) @ d]))


def smallest_admitted_gap(vehicle, make, p, d) -> float:
    """Bisection on the true gap ``g``: smallest one whose obstacle the constraint set admits."""
    def admitted(g):
        return max_separation(vehicle, POSE, make(p, d, g), starts=4) >= D_SAFE

    lo, hi = 0.0, G_HI
    if not admitted(hi) or admitted(lo):
        raise RuntimeError("bisection bracket does not straddle the admitted gap")
    while hi - lo > TOL:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if admitted(mid) else (mid, hi)
    return hi


def wall_scene(vehicle, p, d, g) -> Scene:
    """A room (30 m square) with a 90-degree wedge cut out whose apex -- a reflex vertex of the
    nonconvex workspace -- sits at distance ``g`` beyond outline point ``p`` along ``d``. The
    wedge opens away from the car, so the apex is the nearest feature and the true gap is ``g``."""
    q = to_world(p + g * d)[0]
    dw = to_world(d)[0] - POSE[:2]
    rot = lambda a: np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])  # noqa: E731
    u1, u2 = rot(math.pi / 4) @ dw, rot(-math.pi / 4) @ dw
    wedge = Polygon([q, q + 40 * u1, q + 40 * (u1 + u2), q + 40 * u2])
    room = box(POSE[0] - 15, POSE[1] - 15, POSE[0] + 15, POSE[1] + 15).difference(wedge)
    ring = [list(v) for v in np.asarray(room.exterior.coords)[:-1]]
    return Scene.build(name="room", workspace=ring, obstacles=[], start=list(POSE), goal=list(POSE),
                       vehicle=vehicle, check=False)


def wall_gap(vehicle, p, d) -> float:
    """Smallest true gap to the reflex wall corner that the constraint over every convex piece of
    the room's outside admits (each piece has its own hyperplane, as in the OCP)."""
    fp = Polygon(to_world(body_corners(vehicle)))

    def admitted(g):
        pieces = [pc for pc in environment_pieces(wall_scene(vehicle, p, d, g)) if pc.polygon.distance(fp) < 0.5]
        return min(max_separation(vehicle, POSE, pc.vertices, starts=4) for pc in pieces) >= D_SAFE

    lo, hi = 0.0, G_HI
    if not admitted(hi) or admitted(lo):
        raise RuntimeError("bisection bracket does not straddle the admitted gap")
    while hi - lo > TOL:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if admitted(mid) else (mid, hi)
    return hi


def halfplane_gap(vehicle, p, d) -> float:
    """Smallest gap to the reflex wall corner admitted by the "one half-plane per boundary edge"
    alternative (closed form): each wedge edge's line through the apex must keep all 4 corners
    d_safe on the room side. Shows why that model is not exact for nonconvex workspaces."""
    rot = lambda a: np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])  # noqa: E731
    corners = body_corners(vehicle)
    worst = -math.inf
    for sign in (1.0, -1.0):
        u = rot(sign * math.pi / 4) @ d  # edge direction from the apex (body frame)
        n = rot(-sign * math.pi / 2) @ u  # normal pointing into the wedge (outside W)
        worst = max(worst, (D_SAFE + float(np.max((corners - p) @ n))) / float(n @ d))
    return worst


def grid_gap(test_points: np.ndarray, radii: np.ndarray, make, p, d) -> float:
    """Smallest gap on a grid (``GRID`` spacing) from which on every obstacle ``make(p, d, g)``
    keeps all discs (centres ``test_points`` world frame, ``radii``; 0 for points) >= d_safe
    away: exact point-to-polygon distances (shapely), so only the grid limits the resolution."""
    grid = np.arange(-CORNER_SEARCH, G_HI_SIMPLE + GRID / 2, GRID)
    polys = shapely.polygons(np.array([make(p, d, g) for g in grid]))
    pts = shapely.points(test_points)
    ok = np.all(shapely.distance(pts[None, :], polys[:, None]) - radii[None, :] >= D_SAFE - 1e-12, axis=1)
    bad = np.flatnonzero(~ok)
    if not len(bad):
        return float(grid[0])  # admitted over the whole search range: reported as "<="
    return float(grid[min(bad[-1] + 1, len(grid) - 1)])


def disc_cover(vehicle, k: int):
    """World centres and radii of the k-disc cover of the footprint (equal discs along the axis)."""
    rear, front, hw = -vehicle.rear_overhang, vehicle.length - vehicle.rear_overhang, vehicle.half_width
    seg = (front - rear) / k
    centres = np.array([[rear + seg * (i + 0.5), 0.0] for i in range(k)])
    return to_world(centres), np.full(k, math.hypot(seg / 2, hw))


def between_knots(vehicle, step: float) -> tuple[float, float]:
    """Two knots ``step`` apart along a full-lock arc share one hyperplane per piece, i.e. the
    rows clear the convex hull of both footprints (exact for a convex hull, as above). Against
    point obstacles around the true swept footprint (200 sub-steps): returns the largest excess
    of the swept clearance over the hull clearance (conservatism between knots, > 0) and the
    smallest (< 0: swept area outside the hull, the outer arc sagitta; covered by d_safe)."""
    x0 = np.array([0.0, 0.0, 0.0, 1.0, vehicle.max_steer])
    xs = simulate(x0, np.zeros((200, 2)), step / 200, vehicle.wheelbase)
    fps = footprints(vehicle, xs[:, :3])
    swept = unary_union(fps)
    hull = shapely.convex_hull(unary_union([fps[0], fps[-1]]))
    minx, miny, maxx, maxy = swept.bounds
    gx, gy = np.meshgrid(np.linspace(minx - 0.3, maxx + 0.3, 500), np.linspace(miny - 0.3, maxy + 0.3, 250))
    q = shapely.points(gx.ravel(), gy.ravel())
    d_swept, d_hull = shapely.distance(q, swept), shapely.distance(q, hull)
    near = (d_swept > 1e-9) & (d_swept < 0.3)
    excess = d_swept[near] - d_hull[near]
    return float(excess.max()), float(excess.min())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", default="sedan")
    ap.add_argument("--points", type=int, default=48, help="outline points besides the 4 corners")
    ap.add_argument("--json", default=None, help="write the per-point numbers here")
    args = ap.parse_args()
    veh = vehicle_preset(args.vehicle)
    pts = outline_points(veh, args.points)
    t0 = time.perf_counter()
    rows = []
    for p, d, region in pts:
        row = {"region": region, "point": p.tolist(), "direction": d.tolist()}
        row["face"] = smallest_admitted_gap(veh, face_obstacle, p, d) - D_SAFE
        row["vertex"] = smallest_admitted_gap(veh, vertex_obstacle, p, d) - D_SAFE
        for k in (1, 3):
            centres, radii = disc_cover(veh, k)
            row[f"disc{k}_face"] = grid_gap(centres, radii, face_obstacle, p, d) - D_SAFE
            row[f"disc{k}_vertex"] = grid_gap(centres, radii, vertex_obstacle, p, d) - D_SAFE
        corners = to_world(body_corners(veh))
        row["corners_face"] = grid_gap(corners, np.zeros(4), face_obstacle, p, d) - D_SAFE
        row["corners_vertex"] = grid_gap(corners, np.zeros(4), vertex_obstacle, p, d) - D_SAFE
        rows.append(row)
    walls = []
    for p, d, region in pts[:: max(1, len(pts) // 12)] + pts[-4:]:
        walls.append({"region": region, "conservatism": wall_gap(veh, p, d) - D_SAFE,
                      "halfplanes": halfplane_gap(veh, p, d) - D_SAFE})
    elapsed = time.perf_counter() - t0

    regions = ["front bumper", "rear bumper", "left side", "right side", "corner"]
    cols = ["face", "vertex", "disc1_face", "disc1_vertex", "disc3_face", "disc3_vertex", "corners_face",
            "corners_vertex"]
    print(f"vehicle {veh.name}: {veh.length} x {veh.width} m, d_safe = {D_SAFE} m, heading {POSE[2]} rad")
    print(f"conservatism g* - d_safe [m] (0 exact, > 0 over-cautious, < 0 admits closer than d_safe); "
          f"{len(rows)} outline points, bisection resolution {TOL:g} m\n")
    print(f"{'region':14s}" + "".join(f"{c:>15s}" for c in cols))
    for reg in regions + ["ALL (worst)"]:
        sel = [r for r in rows if reg.startswith("ALL") or r["region"] == reg]
        vals = [max((r[c] for r in sel), key=abs) for c in cols]  # the signed worst
        cells = [f"<={v:.3f}" if v <= -CORNER_SEARCH - D_SAFE + 1e-9 else f"{v:.6f}" for c, v in zip(cols, vals)]
        print(f"{reg:14s}" + "".join(f"{c:>15s}" for c in cells))
    print(f"(<= {-CORNER_SEARCH - D_SAFE:.2f}: an obstacle reaching {CORNER_SEARCH} m into the footprint is still "
          f"admitted -- the search limit, i.e. unsafe; simplified models on a {GRID} m grid)")
    print("\nhyperplane rows vs a nonconvex wall (reflex corner of an L-shaped room at the outline):")
    worst_wall = max(abs(w["conservatism"]) for w in walls)
    print(f"  {len(walls)} outline points, max |conservatism| = {worst_wall:.6f} m; "
          f"one half-plane per wall edge instead: conservatism up to {max(w['halfplanes'] for w in walls):.3f} m "
          f"(min {min(w['halfplanes'] for w in walls):.3f} m)")
    opts = SegmentOptions().resolved(veh)
    print(f"\nbetween knots (shared hyperplane = hull of consecutive footprints), full lock, "
          f"inter_knot_budget {opts.inter_knot_budget} m:")
    for step in (0.5 * opts.max_step, opts.max_step, MAX_STEP_CAP):
        over, under = between_knots(veh, step)
        tag = " (= max_step)" if step == opts.max_step else ""
        print(f"  step {step:.3f} m{tag}: conservatism up to {over:.4f} m (inner side of the turn), "
              f"swept area beyond the hull up to {-under:.4f} m (outer arc; covered by d_safe)")
    hp = max(max(abs(r["face"]), abs(r["vertex"])) for r in rows)
    print(f"\nOCP constraint at a knot (separating hyperplanes): max |conservatism| = {max(hp, worst_wall):.6f} m "
          f"all round (requirement: <= 0.05 m)   [{elapsed:.1f} s]")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"vehicle": veh.name, "d_safe": D_SAFE, "points": rows, "walls": walls}, fh, indent=1)


if __name__ == "__main__":
    main()
