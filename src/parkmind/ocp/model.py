"""The OCP's view of the vehicle models: integrators over :mod:`parkmind.kinematics`.

The dynamics of every platform live in :mod:`parkmind.kinematics` (``Bicycle`` is the paper's
eq. 7 rear-axle kinematic bicycle, ``DiffDrive`` the unicycle of §IV-C); the transcription takes
sizes and the right-hand side from the model. The functions below are the car's (bicycle) entry
points kept for callers that integrate the car directly::

    x' = v cos(theta),  y' = v sin(theta),  theta' = v tan(delta) / L,  v' = a,  delta' = omega_delta

They work on numpy arrays (simulation, checks) and on CasADi symbols (``lib=casadi``).
"""

from __future__ import annotations

import numpy as np

from parkmind.kinematics import Bicycle, model_for
from parkmind.kinematics.base import INTEGRATORS

BICYCLE = Bicycle()
STATE_NAMES = BICYCLE.state_names
CONTROL_NAMES = BICYCLE.control_names

__all__ = ["BICYCLE", "CONTROL_NAMES", "INTEGRATORS", "STATE_NAMES", "bicycle_rhs", "model_for", "simulate",
           "step", "turning_radius"]


def bicycle_rhs(x, u, wheelbase, lib=np):
    """Right-hand side of eq. (7). ``x`` (5,) and ``u`` (2,), numpy or CasADi; returns the same kind."""
    return BICYCLE.rhs(x, u, (wheelbase,), lib)


def step(x, u, dt, wheelbase, *, integrator: str = "rk4", substeps: int = 1, lib=np):
    """One sampling interval of the bicycle of length ``dt`` [s] with zero-order-hold control, split
    into ``substeps`` explicit ``integrator`` steps (``"rk4"`` classic Runge-Kutta 4, ``"euler"``)."""
    return BICYCLE.step(x, u, dt, (wheelbase,), integrator=integrator, substeps=substeps, lib=lib)


def simulate(x0, controls, dt: float, wheelbase: float, *, integrator: str = "rk4", substeps: int = 1) -> np.ndarray:
    """Roll out the bicycle under ``controls`` ``(K, 2)`` from ``x0`` (5,); returns ``(K + 1, 5)``."""
    xs = [np.asarray(x0, dtype=float)]
    for u in np.asarray(controls, dtype=float):
        xs.append(step(xs[-1], u, dt, wheelbase, integrator=integrator, substeps=substeps))
    return np.array(xs)


def turning_radius(delta: float, wheelbase: float) -> float:
    """Radius of the circle the reference point follows at constant steering angle ``delta``. [m]"""
    return wheelbase / np.tan(delta)
