"""Family ``garage``: drive through a garage door off a narrow street.

Frame: the street runs along +x, ``0 <= y <= street_width`` (the far side is a building wall),
``|x| <= 15``. The driveway leaves the street downwards, centred on ``x = 0``: it is
``door_width + 1.0`` m wide, ``driveway_length`` long, with 45-degree kerb flares of up to
0.75 m at the street; then the front wall (0.25 m thick) with the door opening
(``door_width``) and the garage, ``door_width + 0.6`` m wide and ``garage_depth`` deep.
W = street + driveway + door + garage, one nonconvex polygon. Obstacles: a storage cabinet
against the back wall, off to one side (0.9 x 0.45 m), which the car must not hit.

Start: street centre, heading +x, rear axle at ``x = -9``. Goal: in the garage, centred,
0.30 m from the cabinet line; heading -pi/2 (driven in forwards) or +pi/2 when ``back_in = 1``.
"""

from __future__ import annotations

import math

from shapely.geometry import Polygon

from parkmind.scene.builtin._common import build_scene, pose_from_front, pose_from_rear, rect, union_outline
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import SEDAN, VehicleParams

FAMILY = "garage"
STREET_HALF_LENGTH = 15.0  # [m]
FRONT_WALL = 0.25  # [m] thickness of the garage front wall (the door passage)
DRIVEWAY_EXTRA = 1.0  # [m] driveway width beyond the door width
GARAGE_EXTRA = 0.6  # [m] garage interior width beyond the door width
FLARE = 0.75  # [m] kerb flare leg
CABINET = (0.90, 0.45)  # [m] storage cabinet width x depth, in the back-left corner
BACK_GAP = 0.30  # [m] car bumper to the cabinet line


def make_garage(
    *,
    street_width: float = 6.0,  # [m]
    door_width: float = 2.6,  # [m] clear door opening
    driveway_length: float = 2.0,  # [m] street edge to the garage front wall (0: door on the street)
    garage_depth: float = 5.6,  # [m] inside
    back_in: float = 0.0,  # 1.0: reverse into the garage
    vehicle: VehicleParams = SEDAN,
    name: str = "garage-custom",
) -> Scene:
    """Garage off a narrow street (see the module docstring)."""
    dl = driveway_length
    pieces = [rect(-STREET_HALF_LENGTH, 0.0, STREET_HALF_LENGTH, street_width)]
    if dl > 0.0:
        hw = 0.5 * (door_width + DRIVEWAY_EXTRA)
        f = min(FLARE, dl)
        pieces.append(rect(-hw, -dl, hw, 0.0))
        pieces.append(Polygon([(-hw - f, 0.0), (-hw, 0.0), (-hw, -f)]))
        pieces.append(Polygon([(hw, 0.0), (hw + f, 0.0), (hw, -f)]))
    y_in = -dl - FRONT_WALL  # [m] inner face of the front wall
    y_back = y_in - garage_depth
    pieces.append(rect(-0.5 * door_width, y_in, 0.5 * door_width, -dl))
    gw = door_width + GARAGE_EXTRA
    pieces.append(rect(-0.5 * gw, y_back, 0.5 * gw, y_in))
    cabinet = rect(-0.5 * gw, y_back, -0.5 * gw + CABINET[0], y_back + CABINET[1])
    stop = y_back + CABINET[1] + BACK_GAP
    if back_in:
        goal = pose_from_rear(vehicle, 0.0, stop, 0.5 * math.pi)
    else:
        goal = pose_from_front(vehicle, 0.0, stop, -0.5 * math.pi)
    params = {
        "street_width": street_width,
        "door_width": door_width,
        "driveway_length": dl,
        "garage_depth": garage_depth,
        "back_in": float(back_in),
    }
    mode = "Reverse" if back_in else "Drive"
    return build_scene(
        name=name,
        family=FAMILY,
        params=params,
        description=(
            f"{mode} through a {door_width:.2f} m garage door {dl:.1f} m off a {street_width:.2f} m street."
        ),
        workspace=union_outline(pieces),
        obstacles=[cabinet],
        start=Pose(-9.0, 0.5 * street_width, 0.0),
        goal=goal,
        vehicle=vehicle,
    )
