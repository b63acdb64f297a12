"""Shared geometry helpers of the built-in scene generators.

Conventions used by every family module:

* metres and radians; headings counter-clockwise from +x; poses are rear-axle poses;
* polygons are returned as lists of ``[x, y]`` vertices (counter-clockwise, no repeated closing
  vertex), ready for :meth:`Scene.build`;
* the workspace W is composed from axis-aligned pieces with :func:`union_outline` so that its
  outline stays a simple polygon;
* parked cars are :data:`PARKED_CAR_LENGTH` x :data:`PARKED_CAR_WIDTH` rectangles, independent
  of the ego vehicle.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

from shapely.geometry import Polygon, box
from shapely.geometry.polygon import orient
from shapely.ops import unary_union

from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import VehicleParams

PARKED_CAR_LENGTH = 4.50  # [m] a typical mid-size car
PARKED_CAR_WIDTH = 1.85  # [m]
PARKED_CAR_BACK_GAP = 0.30  # [m] parked car's bumper to the back wall / bay end
WALL = 0.20  # [m] thickness of thin partitions and wall stubs

Coords = list[list[float]]


def coords_of(poly: Polygon) -> Coords:
    """Counter-clockwise exterior vertices of a polygon without the closing repeat."""
    ring = orient(poly, 1.0).exterior.coords
    return [[round(x, 9), round(y, 9)] for x, y in list(ring)[:-1]]


def rect(x0: float, y0: float, x1: float, y1: float) -> Polygon:
    """Axis-aligned rectangle between two corners."""
    return box(min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))


def oriented_box(cx: float, cy: float, heading: float, length: float, width: float) -> Polygon:
    """Rectangle of ``length`` along ``heading`` and ``width`` across it, centred at (cx, cy)."""
    c, s = math.cos(heading), math.sin(heading)
    hl, hw = 0.5 * length, 0.5 * width
    pts = [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)]
    return Polygon([(cx + c * u - s * v, cy + s * u + c * v) for u, v in pts])


def parked_car(cx: float, cy: float, heading: float) -> Polygon:
    """A parked car (obstacle) centred at (cx, cy)."""
    return oriented_box(cx, cy, heading, PARKED_CAR_LENGTH, PARKED_CAR_WIDTH)


def union_outline(pieces: Sequence[Polygon]) -> Polygon:
    """Union of touching or overlapping pieces as one simple polygon (collinear vertices removed).

    Raises ``ValueError`` if the pieces do not merge into one polygon without holes: that is a
    generator bug, not a user error.
    """
    merged = unary_union(list(pieces)).simplify(0.0)
    if merged.geom_type != "Polygon" or len(merged.interiors) > 0:
        raise ValueError(f"workspace pieces do not form one simple polygon ({merged.geom_type})")
    return merged


def pose_from_center(vehicle: VehicleParams, cx: float, cy: float, heading: float) -> Pose:
    """Rear-axle pose whose footprint is centred at (cx, cy) with the given heading."""
    d = vehicle.center_offset
    return Pose(cx - d * math.cos(heading), cy - d * math.sin(heading), heading)


def pose_from_front(vehicle: VehicleParams, fx: float, fy: float, heading: float) -> Pose:
    """Rear-axle pose whose front-bumper midpoint is at (fx, fy)."""
    d = vehicle.length - vehicle.rear_overhang
    return Pose(fx - d * math.cos(heading), fy - d * math.sin(heading), heading)


def pose_from_rear(vehicle: VehicleParams, rx: float, ry: float, heading: float) -> Pose:
    """Rear-axle pose whose rear-bumper midpoint is at (rx, ry)."""
    d = vehicle.rear_overhang
    return Pose(rx + d * math.cos(heading), ry + d * math.sin(heading), heading)


def build_scene(
    *,
    name: str,
    family: str,
    params: Mapping[str, float],
    description: str,
    workspace: Polygon,
    obstacles: Sequence[Polygon],
    start: Pose,
    goal: Pose,
    vehicle: VehicleParams,
) -> Scene:
    """Validated :class:`Scene` (``check=True``) with ``source = "builtin:<name>"``."""
    return Scene.build(
        name=name,
        workspace=coords_of(workspace),
        obstacles=[coords_of(o) for o in obstacles],
        start=start.as_list(),
        goal=goal.as_list(),
        vehicle=vehicle,
        family=family,
        params=dict(params),
        description=description,
        source=f"builtin:{name}",
    )
