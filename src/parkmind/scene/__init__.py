"""Scene layer: poses, vehicles, scenes (eq. 1) and the built-in benchmark suite."""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.scene.pose": ("Pose", "wrap_angle"),
    "parkmind.scene.scene": ("Scene",),
    "parkmind.scene.vehicle": ("PRESETS", "VehicleParams", "vehicle_preset"),
})

__all__ = ["PRESETS", "Pose", "Scene", "VehicleParams", "vehicle_preset", "wrap_angle"]
