"""Family ``parallel``: reverse into a parallel slot at a curb.

Frame: the curb is the line ``y = 0`` (bottom edge of W), the street extends to a wall or
opposite curb at ``y = street_width``. The slot spans ``0 <= x <= slot_length`` between the
front bumper of the rear parked car and the rear bumper of the front parked car; two more cars
park 1.0 m beyond each of them. All parked cars keep ``curb_gap`` to the curb. W is the street
rectangle; the parked cars make W \\ O nonconvex. A curb-side tree pit (a 1.2 x 0.6 m
obstacle on the curb line, 0.5 m beyond the outer rear car) closes the kerb lane behind.

Start: in the free lane (centred between the parked cars' outer side and the far wall),
heading +x, rear axle at ``x = start_x`` behind the slot. Goal: centred in the slot, heading +x,
``curb_gap`` from the curb: pull past, reverse in and correct.
"""

from __future__ import annotations

from parkmind.scene.builtin._common import (
    PARKED_CAR_LENGTH,
    PARKED_CAR_WIDTH,
    build_scene,
    parked_car,
    pose_from_center,
    rect,
)
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import SEDAN, VehicleParams

FAMILY = "parallel"
CAR_SPACING = 1.0  # [m] bumper-to-bumper gap between the other parked cars
STREET_OVERHANG = 14.0  # [m] street length beyond each end of the slot


def make_parallel(
    *,
    slot_length: float = 6.3,  # [m] bumper to bumper
    street_width: float = 6.0,  # [m] curb to the opposite wall
    curb_gap: float = 0.20,  # [m] parked cars (and goal) to the curb
    start_x: float = -8.0,  # [m] rear-axle x of the start pose
    vehicle: VehicleParams = SEDAN,
    name: str = "parallel-custom",
) -> Scene:
    """Parallel parking between two cars at a curb (see the module docstring)."""
    L = PARKED_CAR_LENGTH
    car_y = curb_gap + 0.5 * PARKED_CAR_WIDTH
    xs = [-1.5 * L - CAR_SPACING, -0.5 * L, slot_length + 0.5 * L, slot_length + 1.5 * L + CAR_SPACING]
    obstacles = [parked_car(x, car_y, 0.0) for x in xs]
    tree_x = xs[0] - 0.5 * L - 0.5
    obstacles.append(rect(tree_x - 1.2, 0.0, tree_x, 0.6))
    lane_y = 0.5 * (curb_gap + PARKED_CAR_WIDTH + street_width)
    params = {"slot_length": slot_length, "street_width": street_width, "curb_gap": curb_gap, "start_x": start_x}
    return build_scene(
        name=name,
        family=FAMILY,
        params=params,
        description=(
            f"Parallel-park in a {slot_length:.2f} m slot ({slot_length / vehicle.length:.2f} x car length) "
            f"on a {street_width:.2f} m street."
        ),
        workspace=rect(-STREET_OVERHANG, 0.0, slot_length + STREET_OVERHANG, street_width),
        obstacles=obstacles,
        start=Pose(start_x, lane_y, 0.0),
        goal=pose_from_center(vehicle, 0.5 * slot_length, curb_gap + vehicle.half_width, 0.0),
        vehicle=vehicle,
    )
