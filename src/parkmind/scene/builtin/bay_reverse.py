"""Family ``bay-reverse``: reverse into a perpendicular bay between parked cars.

Frame: the aisle runs along +x between the bay entrance line ``y = 0`` and a wall at
``y = aisle_width``; the row of five perpendicular bays lies below it (``-bay_depth <= y <= 0``)
with the target bay centred on ``x = 0``. W is the aisle (``|x| <= 2.5 * bay_width + 9.5``)
joined with the shorter bay row, a nonconvex T-shaped polygon. Obstacles are the four parked
cars in the neighbouring bays (0.30 m from the back wall); the two next to the target bay are
shifted towards it by ``neighbour_offset`` (badly parked neighbours).

Start: in the aisle centre, heading +x, rear axle at ``x = start_x`` (before the bay row).
Goal: in the target bay, front to the aisle (heading +pi/2), rear bumper 0.30 m from the back
wall: the car has to pass the bay and reverse in, usually with several gear changes.
"""

from __future__ import annotations

import math

from parkmind.scene.builtin._common import (
    PARKED_CAR_BACK_GAP,
    PARKED_CAR_LENGTH,
    build_scene,
    parked_car,
    pose_from_rear,
    rect,
    union_outline,
)
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import SEDAN, VehicleParams

FAMILY = "bay-reverse"
AISLE_OVERHANG = 9.5  # [m] aisle length beyond each end of the bay row


def make_bay_reverse(
    *,
    aisle_width: float = 6.0,  # [m] bay entrance line to the opposite wall
    bay_width: float = 2.6,  # [m] bay pitch (line to line)
    bay_depth: float = 5.0,  # [m] entrance line to the back wall
    neighbour_offset: float = 0.0,  # [m] shift of the two adjacent parked cars towards the target
    start_x: float = -10.0,  # [m] rear-axle x of the start pose
    vehicle: VehicleParams = SEDAN,
    name: str = "bay-reverse-custom",
) -> Scene:
    """Perpendicular reverse parking between parked cars (see the module docstring)."""
    half_row = 2.5 * bay_width
    aisle = rect(-half_row - AISLE_OVERHANG, 0.0, half_row + AISLE_OVERHANG, aisle_width)
    row = rect(-half_row, -bay_depth, half_row, 0.0)
    car_y = -bay_depth + PARKED_CAR_BACK_GAP + 0.5 * PARKED_CAR_LENGTH
    xs = [-2.0 * bay_width, -bay_width + neighbour_offset, bay_width - neighbour_offset, 2.0 * bay_width]
    cars = [parked_car(x, car_y, 0.5 * math.pi) for x in xs]
    params = {
        "aisle_width": aisle_width,
        "bay_width": bay_width,
        "bay_depth": bay_depth,
        "neighbour_offset": neighbour_offset,
        "start_x": start_x,
    }
    return build_scene(
        name=name,
        family=FAMILY,
        params=params,
        description=(
            f"Reverse into a {bay_width:.2f} m bay between parked cars from a {aisle_width:.2f} m aisle"
            + (f" (neighbours {neighbour_offset:.2f} m over the line)." if neighbour_offset > 0 else ".")
        ),
        workspace=union_outline([aisle, row]),
        obstacles=cars,
        start=Pose(start_x, 0.5 * aisle_width, 0.0),
        goal=pose_from_rear(vehicle, 0.0, -bay_depth + PARKED_CAR_BACK_GAP, 0.5 * math.pi),
        vehicle=vehicle,
    )
