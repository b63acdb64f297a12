"""Name -> kinematic model (``vehicle.kinematics`` selects one); plugins by ``module:Class``."""

from __future__ import annotations

import importlib

from parkmind.errors import UnsupportedPlatformError
from parkmind.kinematics.base import KinematicModel
from parkmind.kinematics.bicycle import Bicycle
from parkmind.kinematics.diffdrive import DiffDrive

_MODELS: dict[str, KinematicModel] = {"bicycle": Bicycle(), "diffdrive": DiffDrive()}


def register_model(model: KinematicModel | type | str) -> KinematicModel:
    """Register a model instance, class or ``"module:Class"`` path under its ``name``; returns it."""
    if isinstance(model, str):
        module, _, attr = model.partition(":")
        if not module or not attr:
            raise ValueError(f"a model path looks like 'package.module:Class', got {model!r}")
        model = getattr(importlib.import_module(module), attr)
    if isinstance(model, type):
        model = model()
    if not isinstance(model, KinematicModel):
        raise TypeError(f"{model!r} is not a parkmind.kinematics.KinematicModel")
    names = model.state_names[:4]
    if names != ("x", "y", "theta", "v"):
        raise ValueError(f"a model's first four states must be x, y, theta, v; {model.name!r} has {names}")
    if len(model.state_units) != model.nx or len(model.control_units) != model.nu:
        raise ValueError(f"model {model.name!r}: one unit per state and per control")
    _MODELS[model.name] = model
    return model


def known_models() -> list[str]:
    return sorted(_MODELS)


def get_model(name: str) -> KinematicModel:
    try:
        return _MODELS[name]
    except KeyError:
        raise UnsupportedPlatformError(
            f"unknown kinematics {name!r}; known: {', '.join(known_models())} "
            "(register a model with parkmind.kinematics.register_model, docs/adding-a-platform.md)"
        ) from None


def model_for(vehicle) -> KinematicModel:
    """The model of ``vehicle`` (its ``kinematics`` name)."""
    return get_model(getattr(vehicle, "kinematics", "bicycle"))


def require(vehicle, what: str, *, supported: tuple[str, ...] | None = None, capability: str | None = None) -> KinematicModel:
    """The model of ``vehicle`` if ``what`` supports it, else :class:`UnsupportedPlatformError`.

    ``supported`` lists model names; ``capability`` names a truthy model attribute (e.g.
    ``"tracking"``)."""
    model = model_for(vehicle)
    ok = (supported is None or model.name in supported) and (capability is None or getattr(model, capability, None))
    if not ok:
        need = f"kinematics {', '.join(supported)}" if supported is not None else f"a model with {capability!r}"
        raise UnsupportedPlatformError(
            f"{what} does not support vehicle {getattr(vehicle, 'name', '?')!r} (kinematics {model.name!r}); "
            f"it needs {need}. Choose another planner or vehicle preset."
        )
    return model
