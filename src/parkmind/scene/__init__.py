"""Scene layer: poses, vehicles, scenes (eq. 1) and the built-in benchmark suite."""

from parkmind.scene.pose import Pose, wrap_angle
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import PRESETS, VehicleParams, vehicle_preset

__all__ = ["PRESETS", "Pose", "Scene", "VehicleParams", "vehicle_preset", "wrap_angle"]
