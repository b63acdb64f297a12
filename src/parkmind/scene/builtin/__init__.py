"""The built-in benchmark suite: confined parking tasks with nonconvex free space.

Eight families, one generator each (``make_<family>(**params) -> Scene``, every parameter with a
documented default, so a scene can be tightened or relaxed by one number). :data:`INSTANCES`
lists the suite: name -> (family, parameters). Scenes are validated (start and goal footprints
inside W and clear of O), immutable and cached.

>>> builtin_scene("bay-reverse-01").params["bay_width"]
2.6

See docs/builtin-suite.md for the families, their frames and the tightness ranges.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Callable, Mapping

from parkmind.errors import UnknownPresetError
from parkmind.scene.builtin.aisle_exit import make_aisle_exit
from parkmind.scene.builtin.angled import make_angled
from parkmind.scene.builtin.bay_reverse import make_bay_reverse
from parkmind.scene.builtin.clutter import make_clutter
from parkmind.scene.builtin.dead_end import make_dead_end
from parkmind.scene.builtin.garage import make_garage
from parkmind.scene.builtin.l_corridor import make_l_corridor
from parkmind.scene.builtin.parallel import make_parallel
from parkmind.scene.builtin.robot import make_robot_dock, make_robot_doorway, make_robot_partition, make_robot_shelves
from parkmind.scene.builtin.training import PREFIX, training_instances, training_names
from parkmind.scene.scene import Scene

FAMILIES: dict[str, Callable[..., Scene]] = {
    "bay-reverse": make_bay_reverse,
    "parallel": make_parallel,
    "angled": make_angled,
    "garage": make_garage,
    "dead-end": make_dead_end,
    "aisle-exit": make_aisle_exit,
    "l-corridor": make_l_corridor,
    "clutter": make_clutter,
}
# the robot families (differential drive, scene.builtin.robot); their scenes are ROBOT_INSTANCES
ROBOT_FAMILIES: dict[str, Callable[..., Scene]] = {
    "robot-partition": make_robot_partition,
    "robot-doorway": make_robot_doorway,
    "robot-shelves": make_robot_shelves,
    "robot-dock": make_robot_dock,
}

_DEG = math.pi / 180.0

# name -> (family, generator parameters); parameters not given take the generator defaults.
INSTANCES: dict[str, tuple[str, Mapping[str, float]]] = {
    # bay-reverse: aisle 5.0-6.5 m, bay 2.45-2.75 m (vehicle width + 0.60..0.90 m)
    "bay-reverse-01": ("bay-reverse", {"aisle_width": 6.0, "bay_width": 2.60}),
    "bay-reverse-02": ("bay-reverse", {"aisle_width": 6.5, "bay_width": 2.75}),
    "bay-reverse-03": ("bay-reverse", {"aisle_width": 5.5, "bay_width": 2.50, "neighbour_offset": 0.10}),
    "bay-reverse-04": ("bay-reverse", {"aisle_width": 5.0, "bay_width": 2.50, "neighbour_offset": 0.20}),
    "bay-reverse-05": (
        "bay-reverse",
        {"aisle_width": 5.0, "bay_width": 2.45, "neighbour_offset": 0.20, "start_x": 0.0},
    ),
    # parallel: slot 5.80-6.50 m (1.29-1.44 x 4.50 m), street 5.0-6.5 m; 03 and 04 are beyond default HA*
    "parallel-01": ("parallel", {"slot_length": 6.50, "street_width": 6.5}),
    "parallel-02": ("parallel", {"slot_length": 6.40, "street_width": 6.0}),
    "parallel-03": ("parallel", {"slot_length": 6.00, "street_width": 5.5}),
    "parallel-04": ("parallel", {"slot_length": 5.80, "street_width": 5.5}),
    "parallel-05": ("parallel", {"slot_length": 6.30, "street_width": 5.0}),
    # angled: 45-75 degrees, aisle 5.0-5.5 m, bay 2.5-2.75 m, two backed in
    "angled-01": ("angled", {"bay_angle": 45 * _DEG, "aisle_width": 5.0, "bay_width": 2.50}),
    "angled-02": ("angled", {"bay_angle": 60 * _DEG, "aisle_width": 5.0, "bay_width": 2.50}),
    "angled-03": ("angled", {"bay_angle": 75 * _DEG, "aisle_width": 5.0, "bay_width": 2.75}),
    "angled-04": ("angled", {"bay_angle": 75 * _DEG, "aisle_width": 5.5, "bay_width": 2.60, "back_in": 1.0}),
    "angled-05": ("angled", {"bay_angle": 45 * _DEG, "aisle_width": 5.0, "bay_width": 2.50, "back_in": 1.0}),
    # garage: street 5.0-6.5 m, door 2.25-2.75 m, driveway 0-3 m; 04 (door on the street) is beyond default HA*
    "garage-01": ("garage", {"street_width": 6.5, "door_width": 2.75, "driveway_length": 3.0}),
    "garage-02": ("garage", {"street_width": 6.0, "door_width": 2.60, "driveway_length": 2.0}),
    "garage-03": ("garage", {"street_width": 5.5, "door_width": 2.60, "driveway_length": 1.0}),
    "garage-04": ("garage", {"street_width": 5.0, "door_width": 2.25, "driveway_length": 0.0}),
    "garage-05": ("garage", {"street_width": 6.0, "door_width": 2.60, "driveway_length": 3.0, "back_in": 1.0}),
    # dead-end: corridor 4.6-5.5 m, driveway recess 2.8-3.4 m wide, 2.0-5.0 m deep; 03 is beyond default HA*
    "dead-end-01": ("dead-end", {"corridor_width": 5.5, "pocket_width": 3.4}),
    "dead-end-02": ("dead-end", {"corridor_width": 5.0, "pocket_width": 3.2}),
    "dead-end-03": ("dead-end", {"corridor_width": 4.6, "pocket_width": 3.0, "pocket_offset": 5.5}),
    "dead-end-04": (
        "dead-end",
        {"corridor_width": 5.0, "pocket_width": 2.8, "pocket_depth": 4.8, "pocket_offset": 4.5},
    ),
    "dead-end-05": ("dead-end", {"corridor_width": 5.2, "pocket_width": 3.4, "pocket_depth": 2.0, "end_length": 12.0}),
    # aisle-exit: hall 5.0-6.5 m, lane 2.5-2.75 m, gap 2.6-3.5 m
    "aisle-exit-01": ("aisle-exit", {"aisle_width": 6.5, "lane_width": 2.75, "gap_width": 3.5}),
    "aisle-exit-02": ("aisle-exit", {"aisle_width": 6.0, "lane_width": 2.70, "gap_width": 3.0}),
    "aisle-exit-03": ("aisle-exit", {"aisle_width": 5.5, "lane_width": 2.60, "gap_width": 3.0, "lane_length": 5.5}),
    "aisle-exit-04": ("aisle-exit", {"aisle_width": 5.0, "lane_width": 2.70, "gap_width": 2.8, "mouth_chamfer": 2.5}),
    "aisle-exit-05": ("aisle-exit", {"aisle_width": 5.5, "lane_width": 2.50, "gap_width": 2.6, "foot_length": 3.0}),
    # l-corridor: approach 4.0-5.5 m, bay aisle 5.0-5.5 m, bay 2.4-2.75 m, 3.0-4.0 m to pull past;
    # 05 is beyond default HA*
    "l-corridor-01": ("l-corridor", {"corridor_width": 5.5, "bay_width": 2.75, "end_margin": 4.0}),
    "l-corridor-02": ("l-corridor", {"corridor_width": 5.0, "bay_width": 2.60}),
    "l-corridor-03": ("l-corridor", {"corridor_width": 4.5, "aisle_width": 5.0, "bay_width": 2.60, "pillar": 0.6}),
    "l-corridor-04": (
        "l-corridor",
        {"corridor_width": 5.0, "bay_width": 2.70, "end_margin": 3.0, "back_in": 0.0},
    ),
    "l-corridor-05": ("l-corridor", {"corridor_width": 4.0, "aisle_width": 5.0, "bay_width": 2.40, "end_margin": 3.0}),
    # clutter: clearance 0.15-0.40 m around a seeded reference maneuver (bay, exit, k-turn)
    "clutter-01": ("clutter", {"seed": 1, "clearance": 0.40}),
    "clutter-02": ("clutter", {"seed": 5, "clearance": 0.30}),
    "clutter-03": ("clutter", {"seed": 2, "clearance": 0.30}),
    "clutter-04": ("clutter", {"seed": 4, "clearance": 0.20}),
    "clutter-05": ("clutter", {"seed": 6, "clearance": 0.15, "n_obstacles": 30}),
}


# the robot suite (``diffdrive``, paper §IV-C): its own names, not part of ``builtin_names()`` (the
# car's Table I); ``builtin:robot`` in a bench suite, ``robot-partition`` is the paper's task
ROBOT_INSTANCES: dict[str, tuple[str, Mapping[str, float]]] = {
    "robot-partition": ("robot-partition", {}),
    "robot-doorway-01": ("robot-doorway", {}),
    "robot-shelves-01": ("robot-shelves", {}),
    "robot-shelves-02": ("robot-shelves", {"aisle_width": 0.85, "cross_width": 1.3, "aisle_length": 6.0}),
    "robot-dock-01": ("robot-dock", {}),
    "robot-dock-02": ("robot-dock", {"niche_gap": 0.10, "niche_depth": 0.8}),
}


def builtin_names() -> list[str]:
    """Names of the built-in car scenes, sorted (``aisle-exit-01``, ..., ``parallel-05``)."""
    return sorted(INSTANCES)


def robot_names() -> list[str]:
    """Names of the built-in robot scenes (``diffdrive``), sorted."""
    return sorted(ROBOT_INSTANCES)


def family_of(name: str) -> str:
    """Family of a built-in (or training) scene name; raises :class:`UnknownPresetError` for
    unknown names."""
    return _instance(name)[0]


def _instance(name: str) -> tuple[str, Mapping[str, float]]:
    if name in INSTANCES:
        return INSTANCES[name]
    if name in ROBOT_INSTANCES:
        return ROBOT_INSTANCES[name]
    if name.startswith(PREFIX):
        training = training_instances()
        if name in training:
            return training[name]
        known = training_names()
        shown = known if len(known) <= 12 else known[:12] + [f"... ({len(known)} in all; `parkmind scenes list --suite train`)"]
        raise UnknownPresetError("training scene", name, shown)
    raise UnknownPresetError("built-in scene", name, builtin_names() + robot_names())


@lru_cache(maxsize=None)
def builtin_scene(name: str) -> Scene:
    """The built-in scene ``name`` (cached; scenes are immutable); ``train-*`` names are the
    training suite of :mod:`.training`."""
    family, params = _instance(name)
    return {**FAMILIES, **ROBOT_FAMILIES}[family](**dict(params), name=name)


def builtin_suite() -> list[Scene]:
    """All built-in scenes in :func:`builtin_names` order."""
    return [builtin_scene(name) for name in builtin_names()]


__all__ = ["FAMILIES", "INSTANCES", "ROBOT_FAMILIES", "ROBOT_INSTANCES", "builtin_names", "builtin_scene",
           "builtin_suite", "family_of", "robot_names"]
