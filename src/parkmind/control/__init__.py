"""Closed-loop execution (paper §IV): a discrete Stanley--PID controller tracks a reference
trajectory on the kinematic bicycle with actuator limits; the exact footprint is checked every
step. Entry point: :func:`simulate`."""

from parkmind.control.speed_profile import speed_profile  # eager: the function shadows its module's name
from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.control.disturbances": ("Disturbances",),
    "parkmind.control.params": ("ControllerParams",),
    "parkmind.control.reference": ("SegmentPath", "gear_segments"),
    "parkmind.control.result": (
        "GOAL_HEADING_TOL_DEG",
        "GOAL_POSITION_TOL",
        "STATUSES",
        "Collision",
        "SimulationResult",
    ),
    "parkmind.control.simulator": ("simulate",),
    "parkmind.control.speed_profile": ("SpeedProfile",),
    "parkmind.control.stanley": ("stanley_steering",),
})

__all__ = [
    "GOAL_HEADING_TOL_DEG",
    "GOAL_POSITION_TOL",
    "STATUSES",
    "Collision",
    "ControllerParams",
    "Disturbances",
    "SegmentPath",
    "SimulationResult",
    "SpeedProfile",
    "gear_segments",
    "simulate",
    "speed_profile",
    "stanley_steering",
]
