"""Family ``aisle-exit``: leave a narrow dead-end lane and pass an L-shaped partition.

The car-scale version of the paper's real-robot task (Sec. IV-C). Frame: a connecting hall
``0 <= x <= 22``, ``0 <= y <= aisle_width``; the start lane opens upwards from the hall's top
wall at ``3 <= x <= 3 + lane_width`` and is ``lane_length`` deep, its mouth widened by
45-degree chamfers with legs of ``mouth_chamfer`` (with a square mouth a hall under ~6 m leaves
the nose-in sedan no room to turn: the lane holds its nose straight). An L-shaped partition
(0.20 m thick) hangs from the top wall at ``x = 11``, down to ``y = gap_width`` above the floor
wall, with a foot of ``foot_length`` pointing +x along its lower end: the passage below it is
``gap_width`` wide. W = hall + lane (nonconvex); the partition is the obstacle (nonconvex).

Start: nose-in at the end of the lane (heading +pi/2, front bumper 0.30 m from its end).
Goal: behind the partition, heading +x, front bumper 0.50 m from the hall's right wall and the
car 0.30 m below the top wall: reverse out, reorient, pass under the partition, rise to the goal.
"""

from __future__ import annotations

import math

from shapely.geometry import Polygon

from parkmind.scene.builtin._common import WALL, build_scene, pose_from_front, rect, union_outline
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import SEDAN, VehicleParams

FAMILY = "aisle-exit"
HALL_LENGTH = 22.0  # [m]
LANE_X = 3.0  # [m] left edge of the start lane
PARTITION_X = 11.0  # [m] left face of the partition stem
END_GAP = 0.30  # [m] start front bumper to the lane end
GOAL_WALL_GAP = (0.50, 0.30)  # [m] goal front bumper to the right wall, car side to the top wall


def make_aisle_exit(
    *,
    aisle_width: float = 5.5,  # [m] connecting hall, floor wall to top wall
    lane_width: float = 2.7,  # [m] start lane
    lane_length: float = 5.0,  # [m] hall top wall to the lane end
    gap_width: float = 3.0,  # [m] floor wall to the partition's lower face
    foot_length: float = 1.5,  # [m] partition foot beyond the stem
    mouth_chamfer: float = 1.5,  # [m] 45-degree chamfers widening the lane mouth (0: square)
    vehicle: VehicleParams = SEDAN,
    name: str = "aisle-exit-custom",
) -> Scene:
    """Leave a narrow lane and pass under an L-shaped partition (see the module docstring)."""
    aw = aisle_width
    hall = rect(0.0, 0.0, HALL_LENGTH, aw)
    lane = rect(LANE_X, aw, LANE_X + lane_width, aw + lane_length)
    pieces = [hall, lane]
    c = mouth_chamfer
    if c > 0.0:
        x0, x1 = LANE_X, LANE_X + lane_width
        pieces.append(Polygon([(x0 - c, aw), (x0, aw), (x0, aw + c)]))
        pieces.append(Polygon([(x1, aw), (x1 + c, aw), (x1, aw + c)]))
    x0, x1 = PARTITION_X, PARTITION_X + WALL
    partition = Polygon(
        [(x0, gap_width), (x1 + foot_length, gap_width), (x1 + foot_length, gap_width + WALL),
         (x1, gap_width + WALL), (x1, aw), (x0, aw)]
    )
    start = pose_from_front(vehicle, LANE_X + 0.5 * lane_width, aw + lane_length - END_GAP, 0.5 * math.pi)
    goal = pose_from_front(
        vehicle, HALL_LENGTH - GOAL_WALL_GAP[0], aw - GOAL_WALL_GAP[1] - vehicle.half_width, 0.0
    )
    params = {
        "aisle_width": aw,
        "lane_width": lane_width,
        "lane_length": lane_length,
        "gap_width": gap_width,
        "foot_length": foot_length,
        "mouth_chamfer": c,
    }
    return build_scene(
        name=name,
        family=FAMILY,
        params=params,
        description=(
            f"Back out of a {lane_width:.2f} m lane into a {aw:.2f} m hall and pass under an L partition "
            f"({gap_width:.2f} m gap)."
        ),
        workspace=union_outline(pieces),
        obstacles=[partition],
        start=start,
        goal=goal,
        vehicle=vehicle,
    )
