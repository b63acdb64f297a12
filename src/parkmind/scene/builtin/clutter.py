"""Family ``clutter``: park among irregular clutter placed around a known feasible maneuver.

Generation (deterministic for a given ``seed``; only ``random.Random.random`` is used, whose
sequence Python guarantees across versions):

1. A *reference maneuver* of exact circular arcs and straights at 75 % of the vehicle's
   maximum curvature is drawn from the seed (:func:`reference_maneuver`: ``bay``, ``exit`` or
   ``k-turn``, 1-3 gear changes). Its swept footprint ``S`` (convex hulls of footprints
   0.25 m apart, grown by 0.02 m to cover the arcs' chord error) certifies that the scene is
   solvable by that multi-point maneuver.
2. W is the bounding box of ``S`` grown by ``clearance + lot_margin`` with one corner notch
   (a building corner) cut where it does not touch ``S``; W is nonconvex.
3. Obstacles -- boxes, L-shapes and convex polygons of 0.4-2.5 m -- are drawn in W, rejected
   if they touch ``S`` grown by ``clearance`` or another obstacle, and otherwise pushed
   towards ``S`` until their gap is ``clearance`` plus at most 0.15 m, so the clutter hugs the
   maneuver; pieces reaching past W's boundary are clipped 0.10 m inside it. Candidates are
   drawn in one batch of ``10 * n_obstacles`` and accepted in order while they keep 0.10 m from
   each other, up to ``n_obstacles``. Disjoint pieces clear of the boundary keep W \\ O
   connected.

Frame: translated so that W's lower-left corner is the origin. Start: the reference's first
pose; goal: its last pose.
"""

from __future__ import annotations

import math
import random

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Polygon, box

from parkmind.geometry.footprint import footprint_corners
from parkmind.scene.builtin._common import build_scene
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import SEDAN, VehicleParams

FAMILY = "clutter"
CURVATURE_FRACTION = 0.75  # [-] of the vehicle's maximum curvature on reference arcs
SAMPLE_STEP = 0.25  # [m] reference path sampling for the swept footprint
SWEEP_TOLERANCE = 0.02  # [m] growth of the sampled swept footprint (chord error << this)
MAX_EXTRA_GAP = 0.15  # [m] clutter gap beyond the clearance, at most
OBSTACLE_SEPARATION = 0.10  # [m] between clutter pieces
CANDIDATES_PER_OBSTACLE = 10  # [-]
MIN_OBSTACLE_AREA = 0.10  # [m^2] smaller clipped pieces are dropped


def _u(rng: random.Random, lo: float, hi: float) -> float:
    return lo + (hi - lo) * rng.random()


VARIANTS = ("bay", "exit", "k-turn")


def reference_maneuver(rng: random.Random, vehicle: VehicleParams) -> tuple[str, list[tuple[int, float, float]]]:
    """The seeded reference maneuver: its variant and segments ``(direction, curvature [1/m], length [m])``.

    ``bay``: forward, swing away, reverse ~90 degrees into the spot (optionally one forward
    correction). ``exit``: back out of a spot turning 60-90 degrees, then drive away.
    ``k-turn``: forward, reverse, forward, ending at 140-200 degrees from the start heading.
    """
    k = CURVATURE_FRACTION * vehicle.max_curvature
    variant = VARIANTS[min(2, int(3 * rng.random()))]
    side = 1.0 if rng.random() < 0.5 else -1.0

    def arc(direction: int, sign: float, degrees: float) -> tuple[int, float, float]:
        return (direction, sign * k, math.radians(degrees) / k)

    if variant == "bay":
        segs = [(1, 0.0, _u(rng, 1.0, 3.0)), arc(1, side, _u(rng, 30.0, 60.0))]
        segs.append(arc(-1, -side, _u(rng, 25.0, 45.0)))
        if rng.random() < 0.5:
            segs.append(arc(1, side, _u(rng, 8.0, 15.0)))
        segs += [arc(-1, -side, _u(rng, 20.0, 35.0)), (-1, 0.0, _u(rng, 0.8, 2.0))]
    elif variant == "exit":
        segs = [(-1, 0.0, _u(rng, 0.5, 1.5)), arc(-1, side, _u(rng, 60.0, 90.0))]
        segs += [arc(1, -side, _u(rng, 10.0, 30.0)), (1, 0.0, _u(rng, 1.5, 3.5))]
    else:
        segs = [(1, 0.0, _u(rng, 0.5, 1.5)), arc(1, side, _u(rng, 50.0, 70.0))]
        segs += [arc(-1, -side, _u(rng, 50.0, 70.0)), arc(1, side, _u(rng, 40.0, 60.0)), (1, 0.0, _u(rng, 1.0, 2.0))]
    return variant, segs


def integrate(start: Pose, segments, step: float = SAMPLE_STEP) -> np.ndarray:
    """Exact rear-axle poses ``(N, 3)`` along arcs/straights, at most ``step`` apart (both ends included)."""
    x, y, th = start.x, start.y, start.theta
    out = [(x, y, th)]
    for direction, kappa, length in segments:
        n = max(1, math.ceil(length / step))
        s = direction * length * np.arange(1, n + 1) / n
        if abs(kappa) < 1e-12:
            xs, ys, ths = x + s * math.cos(th), y + s * math.sin(th), np.full(n, th)
        else:
            ths = th + kappa * s
            xs = x + (np.sin(ths) - math.sin(th)) / kappa
            ys = y - (np.cos(ths) - math.cos(th)) / kappa
        out.extend(zip(xs, ys, ths))
        x, y, th = out[-1]
    return np.array(out, dtype=float)


def swept_footprint(vehicle: VehicleParams, poses: np.ndarray) -> Polygon:
    """Union of the convex hulls of consecutive footprints, grown by :data:`SWEEP_TOLERANCE`."""
    corners = footprint_corners(vehicle, poses)  # (N, 4, 2)
    pairs = np.concatenate([corners[:-1], corners[1:]], axis=1)  # (N - 1, 8, 2)
    hulls = shapely.convex_hull(shapely.multipoints(pairs))
    return shapely.union_all(hulls).buffer(SWEEP_TOLERANCE, quad_segs=2)


def _shape(rng: random.Random) -> np.ndarray:
    """Vertices of one clutter piece, roughly centred on the origin: box, L or convex polygon."""
    kind = rng.random()
    if kind < 0.45:
        a, b = _u(rng, 0.4, 2.5), _u(rng, 0.4, 1.5)
        pts = np.array([(0.0, 0.0), (a, 0.0), (a, b), (0.0, b)])
    elif kind < 0.7:
        a, b, t = _u(rng, 1.2, 2.5), _u(rng, 0.9, 2.0), _u(rng, 0.3, 0.6)
        pts = np.array([(0.0, 0.0), (a, 0.0), (a, t), (t, t), (t, b), (0.0, b)])
    else:
        r = _u(rng, 0.4, 1.2)
        angles = np.sort([2.0 * math.pi * rng.random() for _ in range(3 + int(4 * rng.random()))])
        pts = np.stack([r * np.cos(angles), r * np.sin(angles)], axis=1)  # convex: on a circle, in order
    pts = pts - pts.mean(axis=0)
    t = 2.0 * math.pi * rng.random()
    c, s = math.cos(t), math.sin(t)
    return pts @ np.array([[c, s], [-s, c]])


def _lot(rng: random.Random, keep_clear: Polygon, grow: float) -> Polygon:
    """Bounding box of ``keep_clear`` grown by ``grow``, minus one seeded corner notch that misses it."""
    x0, y0, x1, y1 = keep_clear.bounds
    x0, y0, x1, y1 = x0 - grow, y0 - grow, x1 + grow, y1 + grow
    lot = box(x0, y0, x1, y1)
    corners = [(x0, y0, 1, 1), (x1, y0, -1, 1), (x1, y1, -1, -1), (x0, y1, 1, -1)]
    first = int(4 * rng.random())
    w, h = _u(rng, 2.0, 4.0), _u(rng, 2.0, 4.0)
    for i in range(4):
        cx, cy, sx, sy = corners[(first + i) % 4]
        notch = box(min(cx, cx + sx * w), min(cy, cy + sy * h), max(cx, cx + sx * w), max(cy, cy + sy * h))
        if not notch.intersects(keep_clear):
            return lot.difference(notch)
    return lot


def _clutter(rng: random.Random, lot: Polygon, reserve: Polygon, n_obstacles: int) -> list[Polygon]:
    """Seeded clutter in ``lot`` outside ``reserve``, pushed against it (see the module docstring)."""
    x0, y0, x1, y1 = lot.bounds
    shapes, extras = [], []
    for _ in range(CANDIDATES_PER_OBSTACLE * n_obstacles):
        shapes.append(_shape(rng) + (_u(rng, x0, x1), _u(rng, y0, y1)))
        extras.append(MAX_EXTRA_GAP * rng.random())
    cands = np.array([Polygon(p) for p in shapes])
    shapely.prepare(reserve)
    free = ~shapely.intersects(reserve, cands)
    cands, shapes, extras = cands[free], [p for p, f in zip(shapes, free) if f], np.array(extras)[free]
    gap = shapely.distance(cands, reserve)
    ends = shapely.get_coordinates(shapely.shortest_line(cands, reserve)).reshape(-1, 2, 2)
    offsets = (ends[:, 1] - ends[:, 0]) * ((gap - extras) / gap)[:, None]
    moved = np.array([Polygon(p + o) for p, o in zip(shapes, offsets)])
    inner = lot.buffer(-OBSTACLE_SEPARATION, join_style="mitre")  # keeps W \\ O connected
    inside = shapely.within(moved, inner)
    moved[~inside] = shapely.intersection(moved[~inside], inner)
    ok = (
        (shapely.get_type_id(moved) == 3)  # Polygon
        & (shapely.area(moved) >= MIN_OBSTACLE_AREA)
        & ~shapely.intersects(reserve, moved)
    )
    kept: list[Polygon] = []
    for piece in moved[ok]:
        if len(kept) >= n_obstacles:
            break
        if not kept or shapely.distance(np.array(kept), piece).min() >= OBSTACLE_SEPARATION:
            kept.append(piece.simplify(0.0))
    return kept


def make_clutter(
    *,
    seed: int = 1,  # reference maneuver, lot notch and clutter
    clearance: float = 0.30,  # [m] clutter to the reference maneuver's swept footprint, at least
    n_obstacles: int = 24,  # clutter pieces, at most
    lot_margin: float = 1.2,  # [m] W beyond the grown swept footprint
    vehicle: VehicleParams = SEDAN,
    name: str = "clutter-custom",
) -> Scene:
    """Seeded clutter around a feasible reference maneuver (see the module docstring)."""
    rng = random.Random(int(seed))
    variant, segments = reference_maneuver(rng, vehicle)
    gear_changes = sum(1 for a, b in zip(segments, segments[1:]) if a[0] != b[0])
    poses = integrate(Pose(0.0, 0.0, 0.0), segments)
    swept = swept_footprint(vehicle, poses)
    reserve = swept.buffer(clearance, quad_segs=2)
    lot = _lot(rng, reserve, lot_margin)
    obstacles = _clutter(rng, lot, reserve, int(n_obstacles))
    x0, y0 = lot.bounds[:2]
    lot = affinity.translate(lot, -x0, -y0)  # W's lower-left corner at the origin
    obstacles = [affinity.translate(o, -x0, -y0) for o in obstacles]
    start = Pose(poses[0, 0] - x0, poses[0, 1] - y0, poses[0, 2])
    goal = Pose(poses[-1, 0] - x0, poses[-1, 1] - y0, poses[-1, 2])
    params = {"seed": int(seed), "clearance": clearance, "n_obstacles": int(n_obstacles), "lot_margin": lot_margin}
    return build_scene(
        name=name,
        family=FAMILY,
        params=params,
        description=(
            f"Park among {len(obstacles)} irregular obstacles kept {clearance:.2f} m from a feasible "
            f"{gear_changes}-gear-change {variant} maneuver (seed {int(seed)})."
        ),
        workspace=lot,
        obstacles=obstacles,
        start=start,
        goal=goal,
        vehicle=vehicle,
    )
