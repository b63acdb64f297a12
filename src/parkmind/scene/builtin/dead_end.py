"""Family ``dead-end``: turn around at the end of a narrow dead-end street.

Frame: the street runs along +x, ``0 <= y <= corridor_width``, and ends at a wall at ``x = 0``;
W extends to ``x = -(end_length + 12)``. A car is parked at the lower kerb (0.20 m from it)
with its front bumper at ``x = -end_length``, so the free turning area is the last
``end_length`` metres. A driveway recess (``pocket_depth > 0``) opens in the upper wall,
``pocket_width`` wide, its far side ``pocket_offset`` from the end wall (room to pull past it);
W is then nonconvex. Refuse bins (0.7 x 1.2 m) stand in the lower corner at the end wall.

Start: street centre, heading +x, rear bumper 0.30 m past the parked car's front. Goal: facing
out (heading pi) in the lane beside the parked car, centred between it and the upper wall. The
car must turn 180 degrees: pull past the recess, back into it, drive out the other way (a
three-point turn with corrections), or, without a recess, a many-point turn in the street.
"""

from __future__ import annotations

import math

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

FAMILY = "dead-end"
KERB_GAP = 0.20  # [m] parked car to the lower kerb
EXIT_LENGTH = 12.0  # [m] street beyond the end zone
BINS = (0.70, 1.20)  # [m] refuse bins: depth along x, width along y
GOAL_BACK = 1.5  # [m] goal centre behind the parked car's front bumper


def make_dead_end(
    *,
    corridor_width: float = 5.0,  # [m] wall to wall
    end_length: float = 11.0,  # [m] parked car's front bumper to the end wall
    pocket_width: float = 3.2,  # [m] recess width along the street
    pocket_depth: float = 5.0,  # [m] recess depth (0: no recess)
    pocket_offset: float = 5.0,  # [m] end wall to the recess's far side
    vehicle: VehicleParams = SEDAN,
    name: str = "dead-end-custom",
) -> Scene:
    """Turn-around in a dead end (see the module docstring)."""
    cw = corridor_width
    pieces = [rect(-(end_length + EXIT_LENGTH), 0.0, 0.0, cw)]
    if pocket_depth > 0.0:
        pieces.append(rect(-pocket_offset - pocket_width, cw, -pocket_offset, cw + pocket_depth))
    car = parked_car(-end_length - 0.5 * PARKED_CAR_LENGTH, KERB_GAP + 0.5 * PARKED_CAR_WIDTH, 0.0)
    bins = rect(-BINS[0], 0.0, 0.0, BINS[1])
    lane_y = 0.5 * (KERB_GAP + PARKED_CAR_WIDTH + cw)
    params = {
        "corridor_width": cw,
        "end_length": end_length,
        "pocket_width": pocket_width,
        "pocket_depth": pocket_depth,
        "pocket_offset": pocket_offset,
    }
    recess = f" with a {pocket_width:.1f} x {pocket_depth:.1f} m recess" if pocket_depth > 0 else ""
    return build_scene(
        name=name,
        family=FAMILY,
        params=params,
        description=f"Turn around in a {cw:.2f} m wide dead end{recess} ({end_length:.1f} m free before the wall).",
        workspace=union_outline(pieces),
        obstacles=[car, bins],
        start=Pose(-end_length + 0.30 + vehicle.rear_overhang, 0.5 * cw, 0.0),
        goal=pose_from_center(vehicle, -end_length - GOAL_BACK, lane_y, math.pi),
        vehicle=vehicle,
    )
