"""The numbers ``parkmind scenes show`` prints (and the web page's scene panel shows), as a
JSON-ready dict: vehicle, workspace size and area, and for start and goal the world pose, the
full-footprint signed clearance with what is nearest, and the clearance radius rho (eq. 3)."""

from __future__ import annotations

import math

import numpy as np

from parkmind.geometry.clearance import signed_clearance
from parkmind.geometry.cspace import clearance_radius
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene

RHO_CAP = 1.0  # [m] default cap rho_cap of the clearance radius (eq. 3)


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def pose_summary(scene: Scene, pose: Pose, *, rho_cap: float = RHO_CAP) -> dict:
    """World pose, signed clearance (value, what is nearest, witness point) and rho of a
    local-frame pose. ``clearance_index`` is the obstacle index, or the workspace edge index
    for kind 'boundary'; a non-finite clearance (vehicle fits nowhere) is written as null."""
    world = scene.to_world(pose)
    clr = signed_clearance(scene, pose)
    witness = np.asarray(clr.point_on_environment, dtype=float)
    return {
        "world": [world.x, world.y, world.theta],
        "theta_deg": math.degrees(world.theta),
        "clearance_m": _finite_or_none(clr.value),
        "clearance_kind": clr.kind,
        "clearance_index": None if clr.index is None else int(clr.index),
        "clearance_point_world": scene.world_xy(witness).tolist() if np.all(np.isfinite(witness)) else None,
        "rho_m": float(clearance_radius(scene, pose, rho_cap=rho_cap)),
    }


def scene_summary(scene: Scene, *, rho_cap: float = RHO_CAP) -> dict:
    """The numbers ``scenes show`` prints, as a JSON-ready dict (lengths in metres)."""
    x0, y0, x1, y1 = scene.workspace.bounds
    veh = scene.vehicle
    return {
        "name": scene.name,
        "family": scene.family,
        "description": scene.description,
        "source": scene.source,
        "params": dict(scene.params),
        "vehicle": {
            "name": veh.name,
            "kinematics": veh.kinematics,
            "length_m": veh.length,
            "width_m": veh.width,
            "wheelbase_m": veh.wheelbase,
            "min_turning_radius_m": veh.min_turning_radius,
        },
        "workspace": {
            "width_m": x1 - x0,
            "height_m": y1 - y0,
            "area_m2": scene.workspace.area,
            "free_area_m2": scene.free_space.area,
            "vertices": len(scene.workspace.exterior.coords) - 1,
        },
        "obstacle_count": len(scene.obstacles),
        "origin": list(scene.origin),
        "rho_cap_m": rho_cap,
        "start": pose_summary(scene, scene.start, rho_cap=rho_cap),
        "goal": pose_summary(scene, scene.goal, rho_cap=rho_cap),
    }
