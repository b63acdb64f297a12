"""Family ``l-corridor``: a bay at the end of a narrow L-shaped corridor.

Frame: leg 1, the narrow approach, runs along +x, ``-leg1_length <= x <= aisle_width``,
``0 <= y <= corridor_width``; leg 2, the bay aisle, turns left at the corner and runs up,
``0 <= x <= aisle_width``, ``0 <= y <= corridor_width + leg2_length`` (inner corner at
``(0, corridor_width)``, closed end wall at the top). Two bays open to the left off leg 2 near
its end,
``-bay_depth <= x <= 0``, each ``bay_width`` wide, the upper one's top edge ``end_margin`` below
the end wall (the room there is all there is to pull past the bay). The lower bay holds a
parked car (nose in); the upper one is the target. W = the L plus the bay pair (nonconvex).
A square pillar of side ``pillar`` (none if 0) stands in the inner corner of the L.

Start: leg 1 centre, heading +x, rear axle 2 m from the open end. Goal: in the upper bay,
centred, bumper 0.30 m from its back wall; heading 0 (backed in, the default ``back_in = 1``)
or pi (driven in forwards, ``back_in = 0``).
"""

from __future__ import annotations

import math

from parkmind.scene.builtin._common import (
    PARKED_CAR_BACK_GAP,
    PARKED_CAR_LENGTH,
    build_scene,
    parked_car,
    pose_from_front,
    pose_from_rear,
    rect,
    union_outline,
)
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import SEDAN, VehicleParams

FAMILY = "l-corridor"


def make_l_corridor(
    *,
    corridor_width: float = 4.5,  # [m] leg 1
    aisle_width: float = 5.5,  # [m] leg 2, the bay aisle
    bay_width: float = 2.6,  # [m]
    bay_depth: float = 5.0,  # [m]
    leg1_length: float = 12.0,  # [m] open end to the corner's inner wall line (x = 0)
    leg2_length: float = 11.0,  # [m] corner's inner wall line (y = corridor_width) to the end wall
    end_margin: float = 3.5,  # [m] target bay's top edge below the end wall
    pillar: float = 0.0,  # [m] side of the inner-corner pillar (0: none)
    back_in: float = 1.0,  # 1.0: reverse into the bay, 0.0: drive in forwards
    vehicle: VehicleParams = SEDAN,
    name: str = "l-corridor-custom",
) -> Scene:
    """Bay at the end of an L corridor (see the module docstring)."""
    cw, aw = corridor_width, aisle_width
    y_end = cw + leg2_length
    y_top = y_end - end_margin
    pieces = [
        rect(-leg1_length, 0.0, aw, cw),
        rect(0.0, 0.0, aw, y_end),
        rect(-bay_depth, y_top - 2.0 * bay_width, 0.0, y_top),
    ]
    car_x = -bay_depth + PARKED_CAR_BACK_GAP + 0.5 * PARKED_CAR_LENGTH
    obstacles = [parked_car(car_x, y_top - 1.5 * bay_width, math.pi)]
    if pillar > 0.0:
        obstacles.append(rect(0.0, cw - pillar, pillar, cw))
    y_goal = y_top - 0.5 * bay_width
    if back_in:
        goal = pose_from_rear(vehicle, -bay_depth + PARKED_CAR_BACK_GAP, y_goal, 0.0)
    else:
        goal = pose_from_front(vehicle, -bay_depth + PARKED_CAR_BACK_GAP, y_goal, math.pi)
    params = {
        "corridor_width": cw,
        "aisle_width": aw,
        "bay_width": bay_width,
        "bay_depth": bay_depth,
        "leg1_length": leg1_length,
        "leg2_length": leg2_length,
        "end_margin": end_margin,
        "pillar": pillar,
        "back_in": float(back_in),
    }
    mode = "Reverse" if back_in else "Drive"
    return build_scene(
        name=name,
        family=FAMILY,
        params=params,
        description=(
            f"{mode} into a {bay_width:.2f} m bay off a {aw:.2f} m aisle at the end of a {cw:.2f} m L-shaped corridor"
            + (f" with a {pillar:.2f} m corner pillar." if pillar > 0 else ".")
        ),
        workspace=union_outline(pieces),
        obstacles=obstacles,
        start=Pose(-leg1_length + 2.0, 0.5 * cw, 0.0),
        goal=goal,
        vehicle=vehicle,
    )
