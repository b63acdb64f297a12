"""Robot families: indoor tasks for the differential-drive robot (``diffdrive`` preset, 0.80 x
0.60 m, reference point at its centre; it turns in place), after the paper's §IV-C experiment.

* ``robot-partition`` (paper §IV-C): the robot stands at the closed end of a narrow dead-end
  aisle (too narrow to turn: ``aisle_width`` < its 1.0 m diagonal), facing the end. It must leave
  the aisle in reverse, reorient in the connecting hall, pass around a partition through the gap
  above it and reach the marked goal behind the partition. Frame: the hall is
  ``0 <= x <= hall_length``, ``0 <= y <= hall_width``; the aisle rises from the hall's upper wall
  at ``aisle_x``; the partition is a wall at ``x = partition_x`` from the floor up to
  ``hall_width - gap_width``.
* ``robot-doorway``: from one room through a door into the next, to a goal against the far wall
  (the door is the only passage; the start faces away from it).
* ``robot-shelves``: a tight turn between shelves: up one shelf aisle, through the cross aisle at
  its end (barely wider than the robot's diagonal) and down the next aisle.
* ``robot-dock``: docking at a wall: the goal is in a charging niche, front 0.10 m from the wall,
  0.15 m each side; the last move must be a straight approach.
"""

from __future__ import annotations

import math

from parkmind.scene.builtin._common import WALL, build_scene, pose_from_center, pose_from_front, rect, union_outline
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import DIFFDRIVE, VehicleParams

END_GAP = 0.15  # [m] robot front to the aisle end wall at the start


def make_robot_partition(
    *,
    aisle_width: float = 1.0,  # [m] dead-end aisle (robot diagonal 1.0 m: no turning inside)
    aisle_length: float = 2.5,  # [m]
    aisle_x: float = 1.0,  # [m] left wall of the aisle
    hall_width: float = 3.0,  # [m] connecting hall (y extent)
    hall_length: float = 8.0,  # [m]
    partition_x: float = 4.5,  # [m] partition centre line
    gap_width: float = 1.0,  # [m] passage between the partition top and the hall's upper wall
    goal_offset: float = 2.0,  # [m] goal centre right of the partition
    goal_y: float = 1.0,  # [m] goal centre height
    vehicle: VehicleParams = DIFFDRIVE,
    name: str = "robot-partition-custom",
) -> Scene:
    """Leave a dead-end aisle in reverse, reorient, pass around a partition (module docstring)."""
    hall = rect(0.0, 0.0, hall_length, hall_width)
    aisle = rect(aisle_x, hall_width, aisle_x + aisle_width, hall_width + aisle_length)
    partition = rect(partition_x - 0.5 * WALL, 0.0, partition_x + 0.5 * WALL, hall_width - gap_width)
    cx = aisle_x + 0.5 * aisle_width
    start = pose_from_front(vehicle, cx, hall_width + aisle_length - END_GAP, 0.5 * math.pi)
    goal = pose_from_center(vehicle, partition_x + goal_offset, goal_y, -0.5 * math.pi)
    params = {"aisle_width": aisle_width, "aisle_length": aisle_length, "aisle_x": aisle_x, "hall_width": hall_width,
              "hall_length": hall_length, "partition_x": partition_x, "gap_width": gap_width,
              "goal_offset": goal_offset, "goal_y": goal_y}
    return build_scene(
        name=name, family="robot-partition", params=params,
        description=(f"Robot: back out of a {aisle_width:.2f} m dead-end aisle, reorient in the hall and pass around "
                     f"a partition ({gap_width:.2f} m gap) to the goal."),
        workspace=union_outline([hall, aisle]), obstacles=[partition], start=start, goal=goal, vehicle=vehicle,
    )


def make_robot_doorway(
    *,
    room_size: float = 4.0,  # [m] each room is square
    door_width: float = 0.9,  # [m]
    door_y: float = 2.0,  # [m] door centre
    table: float = 1.0,  # [m] side of a square table in the second room (0: none)
    vehicle: VehicleParams = DIFFDRIVE,
    name: str = "robot-doorway-custom",
) -> Scene:
    """Through a door into the next room (module docstring)."""
    s = room_size
    a = rect(0.0, 0.0, s, s)
    door = rect(s, door_y - 0.5 * door_width, s + WALL, door_y + 0.5 * door_width)
    b = rect(s + WALL, 0.0, 2 * s + WALL, s)
    obstacles = []
    if table > 0.0:
        tx = s + WALL + 0.5 * s
        obstacles.append(rect(tx - 0.5 * table, 0.5 * s - 0.5 * table, tx + 0.5 * table, 0.5 * s + 0.5 * table))
    start = pose_from_center(vehicle, 1.5, 1.0, math.pi)
    goal = pose_from_front(vehicle, 2 * s + WALL - 0.8, s - 0.15, 0.5 * math.pi)
    params = {"room_size": s, "door_width": door_width, "door_y": door_y, "table": table}
    return build_scene(
        name=name, family="robot-doorway", params=params,
        description=f"Robot: through a {door_width:.2f} m door into the next room, to a goal against its far wall.",
        workspace=union_outline([a, door, b]), obstacles=obstacles, start=start, goal=goal, vehicle=vehicle,
    )


def make_robot_shelves(
    *,
    aisle_width: float = 1.0,  # [m] shelf aisles (no turning inside)
    shelf_depth: float = 1.2,  # [m] shelf row between the two aisles
    aisle_length: float = 5.0,  # [m]
    cross_width: float = 1.4,  # [m] cross aisle at the far end (turning room: the diagonal is 1.0 m)
    cross_overhang: float = 0.4,  # [m] the cross aisle reaches this far past the outer aisle walls
    vehicle: VehicleParams = DIFFDRIVE,
    name: str = "robot-shelves-custom",
) -> Scene:
    """Up one shelf aisle and down the next through a tight cross aisle (module docstring)."""
    w, L = aisle_width, aisle_length
    first = rect(0.0, 0.0, w, L)
    second = rect(w + shelf_depth, 0.0, 2 * w + shelf_depth, L)
    cross = rect(-cross_overhang, L, 2 * w + shelf_depth + cross_overhang, L + cross_width)
    start = pose_from_center(vehicle, 0.5 * w, 1.0, 0.5 * math.pi)
    goal = pose_from_center(vehicle, 1.5 * w + shelf_depth, 1.5, -0.5 * math.pi)
    params = {"aisle_width": w, "shelf_depth": shelf_depth, "aisle_length": L, "cross_width": cross_width,
              "cross_overhang": cross_overhang}
    return build_scene(
        name=name, family="robot-shelves", params=params,
        description=(f"Robot: up a {w:.2f} m shelf aisle, a tight turn through the {cross_width:.2f} m cross aisle, "
                     "down the next aisle."),
        workspace=union_outline([first, second, cross]), obstacles=[], start=start, goal=goal, vehicle=vehicle,
    )


def make_robot_dock(
    *,
    room_length: float = 6.0,  # [m]
    room_width: float = 4.0,  # [m]
    niche_gap: float = 0.15,  # [m] each side of the robot in the charging niche
    niche_depth: float = 0.6,  # [m] niche walls out from the dock wall
    crate: float = 1.2,  # [m] side of a crate in the middle of the room (0: none)
    vehicle: VehicleParams = DIFFDRIVE,
    name: str = "robot-dock-custom",
) -> Scene:
    """Dock in a charging niche at the wall (module docstring)."""
    dock_x = 0.75 * room_length
    half = 0.5 * vehicle.width + niche_gap
    posts = [rect(dock_x - half - WALL, room_width - niche_depth, dock_x - half, room_width),
             rect(dock_x + half, room_width - niche_depth, dock_x + half + WALL, room_width)]
    obstacles = list(posts)
    if crate > 0.0:
        cx, cy = 0.45 * room_length, 0.45 * room_width
        obstacles.append(rect(cx - 0.5 * crate, cy - 0.5 * crate, cx + 0.5 * crate, cy + 0.5 * crate))
    start = pose_from_center(vehicle, 1.0, 1.0, 0.0)
    goal = pose_from_front(vehicle, dock_x, room_width - 0.10, 0.5 * math.pi)
    params = {"room_length": room_length, "room_width": room_width, "niche_gap": niche_gap,
              "niche_depth": niche_depth, "crate": crate}
    return build_scene(
        name=name, family="robot-dock", params=params,
        description=f"Robot: dock in a charging niche at the wall ({niche_gap:.2f} m each side, front 0.10 m from it).",
        workspace=rect(0.0, 0.0, room_length, room_width), obstacles=obstacles, start=start, goal=goal, vehicle=vehicle,
    )
