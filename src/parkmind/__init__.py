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
from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.scene.pose": ("Pose",),
    "parkmind.scene.scene": ("Scene",),
    "parkmind.scene.vehicle": ("VehicleParams", "vehicle_preset"),
})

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
