"""Closed-loop execution (paper §IV): a discrete Stanley--PID controller tracks a reference
trajectory on the kinematic bicycle with actuator limits; the exact footprint is checked every
step. Entry point: :func:`simulate`."""

from parkmind.control.disturbances import Disturbances
from parkmind.control.params import ControllerParams
from parkmind.control.reference import SegmentPath, gear_segments
from parkmind.control.result import (
    GOAL_HEADING_TOL_DEG,
    GOAL_POSITION_TOL,
    STATUSES,
    Collision,
    SimulationResult,
)
from parkmind.control.simulator import simulate
from parkmind.control.speed_profile import SpeedProfile, speed_profile
from parkmind.control.stanley import stanley_steering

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
