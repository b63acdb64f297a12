"""Family ``angled``: park in an angled bay (forward in, or back in against the slant).

Frame: the aisle runs along +x between the bay entrance line ``y = 0`` and a wall at
``y = aisle_width``; below it a row of five bays slanted at ``bay_angle`` to the aisle
(pi/2 would be perpendicular). Bay ``i`` (``i = -2..2``, target ``i = 0``) has its entrance
centred at ``x = i * bay_width / sin(bay_angle)`` and its axis along ``u``: for forward entry
``u = (cos a, -sin a)`` (a car driving +x turns right into it); for back-in angle parking
(``back_in = 1``) ``u = (-cos a, -sin a)`` (the car passes the bay and reverses in, ending
nose-out towards the traffic direction). The four neighbouring bays hold parked cars whose
aisle-side corners stay 0.20 m behind the entrance line; the row is 0.30 m deeper than their
far corners. W is the aisle joined with the slanted row (a parallelogram), a nonconvex polygon.

Start: in the aisle centre, heading +x, before the row. Goal: in the target bay, placed like the
parked cars, heading ``-bay_angle`` (forward in) or ``+bay_angle`` (back in).
"""

from __future__ import annotations

import math

from shapely.geometry import Polygon

from parkmind.scene.builtin._common import (
    PARKED_CAR_LENGTH,
    PARKED_CAR_WIDTH,
    build_scene,
    parked_car,
    pose_from_center,
    rect,
    union_outline,
)
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import SEDAN, VehicleParams

FAMILY = "angled"
ENTRANCE_SETBACK = 0.20  # [m] parked cars' corners behind the entrance line
ROW_BACK_GAP = 0.30  # [m] parked cars' far corners to the back of the row
AISLE_OVERHANG = 8.0  # [m] aisle length beyond each end of the row


def make_angled(
    *,
    bay_angle: float = math.pi / 3,  # [rad] between the bay axis and the aisle, in (0, pi/2)
    aisle_width: float = 5.5,  # [m] entrance line to the opposite wall
    bay_width: float = 2.6,  # [m] measured across the bay axis
    back_in: float = 0.0,  # 1.0: back-in angle parking, 0.0: forward entry
    start_offset: float = 4.0,  # [m] start rear axle before the row's entrance edge
    vehicle: VehicleParams = SEDAN,
    name: str = "angled-custom",
) -> Scene:
    """Angled-bay parking (see the module docstring)."""
    a = bay_angle
    if not 0.0 < a < 0.5 * math.pi:
        raise ValueError(f"bay_angle must lie in (0, pi/2) rad, got {a}")
    sign = -1.0 if back_in else 1.0
    ux, uy = sign * math.cos(a), -math.sin(a)
    pitch = bay_width / math.sin(a)  # [m] along the aisle
    hw = 0.5 * PARKED_CAR_WIDTH
    near = (hw * math.cos(a) + ENTRANCE_SETBACK) / math.sin(a)  # [m] along u, entrance to car end
    s_center = near + 0.5 * PARKED_CAR_LENGTH
    depth = (near + PARKED_CAR_LENGTH) * math.sin(a) + hw * math.cos(a) + ROW_BACK_GAP  # [m] across the aisle
    shift = depth * ux / math.sin(a)  # [m] x-offset of the row's back edge
    x0, x1 = -2.5 * pitch, 2.5 * pitch
    row = Polygon([(x0, 0.0), (x1, 0.0), (x1 + shift, -depth), (x0 + shift, -depth)])
    ax0 = min(x0, x0 + shift) - AISLE_OVERHANG
    ax1 = max(x1, x1 + shift) + AISLE_OVERHANG
    aisle = rect(ax0, 0.0, ax1, aisle_width)
    axis = math.atan2(uy, ux)
    cars = [parked_car(i * pitch + s_center * ux, s_center * uy, axis) for i in (-2, -1, 1, 2)]
    goal_heading = axis + math.pi if back_in else axis
    goal = pose_from_center(vehicle, s_center * ux, s_center * uy, goal_heading)
    params = {
        "bay_angle": a,
        "aisle_width": aisle_width,
        "bay_width": bay_width,
        "back_in": float(back_in),
        "start_offset": start_offset,
    }
    mode = "Back into" if back_in else "Drive forward into"
    return build_scene(
        name=name,
        family=FAMILY,
        params=params,
        description=(
            f"{mode} a {bay_width:.2f} m bay angled at {math.degrees(a):.0f} deg from a {aisle_width:.2f} m aisle."
        ),
        workspace=union_outline([aisle, row]),
        obstacles=cars,
        start=Pose(x0 - start_offset, 0.5 * aisle_width, 0.0),
        goal=goal,
        vehicle=vehicle,
    )
