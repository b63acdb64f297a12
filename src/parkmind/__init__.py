"""parkmind: narrow-space parking by semantic maneuver decisions grounded in optimal control.

Layers (one subpackage each): ``scene`` (poses, vehicles, scenes, built-in suite),
``geometry`` (exact footprint geometry), ``io`` (file front door), ``viz`` (pictures; the only
place that imports matplotlib), ``cli`` (command line).
"""

from parkmind.errors import (
    CollisionError,
    ParkmindError,
    SceneFormatError,
    UnknownPresetError,
)
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import VehicleParams, vehicle_preset

__version__ = "0.1.0"

__all__ = [
    "CollisionError",
    "ParkmindError",
    "Pose",
    "Scene",
    "SceneFormatError",
    "UnknownPresetError",
    "VehicleParams",
    "vehicle_preset",
    "__version__",
]
