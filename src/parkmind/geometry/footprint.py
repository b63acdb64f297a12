"""The oriented rectangular vehicle footprint F(p), single and batched.

Corner order is counter-clockwise: rear-right, front-right, front-left, rear-left.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from parkmind.scene.pose import Pose
from parkmind.scene.vehicle import VehicleParams


def body_corners(vehicle: VehicleParams) -> np.ndarray:
    """Footprint corners in the body frame (reference point at the origin, heading +x). (4, 2) [m]"""
    rear, front, hw = -vehicle.rear_overhang, vehicle.length - vehicle.rear_overhang, vehicle.half_width
    return np.array([[rear, -hw], [front, -hw], [front, hw], [rear, hw]])


def footprint_corners(vehicle: VehicleParams, poses) -> np.ndarray:
    """World-frame footprint corners for an array of poses ``(N, 3)`` -> ``(N, 4, 2)``; a single
    pose ``(3,)`` gives ``(4, 2)``."""
    p = np.asarray(poses.as_array() if isinstance(poses, Pose) else poses, dtype=float)
    single = p.ndim == 1
    p = np.atleast_2d(p)
    c, s = np.cos(p[:, 2]), np.sin(p[:, 2])
    local = body_corners(vehicle)
    xs = p[:, None, 0] + c[:, None] * local[None, :, 0] - s[:, None] * local[None, :, 1]
    ys = p[:, None, 1] + s[:, None] * local[None, :, 0] + c[:, None] * local[None, :, 1]
    out = np.stack([xs, ys], axis=-1)
    return out[0] if single else out


def footprint(vehicle: VehicleParams, pose) -> Polygon:
    """Footprint polygon F(p) of one pose (a :class:`Pose` or ``(x, y, theta)``)."""
    return Polygon(footprint_corners(vehicle, pose))


def footprints(vehicle: VehicleParams, poses) -> np.ndarray:
    """Footprint polygons for ``(N, 3)`` poses, as a numpy array of shapely polygons."""
    corners = footprint_corners(vehicle, np.atleast_2d(np.asarray(poses, dtype=float)))
    return shapely.polygons(corners)
