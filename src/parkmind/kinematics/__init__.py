"""Vehicle kinematic models: the one component every layer takes platform details from.

``model_for(vehicle)`` (or ``get_model(name)``) returns the :class:`KinematicModel` selected by
``vehicle.kinematics``; :func:`register_model` adds a platform (docs/adding-a-platform.md).
"""

from __future__ import annotations

from parkmind.kinematics.base import MODE_SIGN, KinematicModel, Limit
from parkmind.kinematics.bicycle import Bicycle
from parkmind.kinematics.diffdrive import DiffDrive
from parkmind.kinematics.registry import get_model, known_models, model_for, register_model, require

__all__ = [
    "MODE_SIGN", "Bicycle", "DiffDrive", "KinematicModel", "Limit",
    "get_model", "known_models", "model_for", "register_model", "require",
]
