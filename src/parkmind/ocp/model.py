"""Rear-axle kinematic bicycle (paper eq. 7) and its explicit integrators.

State ``x = [x, y, theta, v, delta]`` (m, m, rad, m/s, rad), control ``u = [a, omega_delta]``
(m/s^2, rad/s), wheelbase ``L`` [m]::

    x' = v cos(theta),  y' = v sin(theta),  theta' = v tan(delta) / L,  v' = a,  delta' = omega_delta

The same functions work on numpy arrays (simulation, checks) and on CasADi symbols (the OCP):
they only use ``+ - * /`` and the ``cos``/``sin``/``tan`` of the backend module passed in.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

NX = 5  # state dimension
NU = 2  # control dimension
STATE_NAMES = ("x", "y", "theta", "v", "delta")
CONTROL_NAMES = ("a", "steer_rate")
INTEGRATORS = ("rk4", "euler")


def bicycle_rhs(x, u, wheelbase, lib=np):
    """Right-hand side of eq. (7). ``x`` (5,) and ``u`` (2,), numpy or CasADi; returns the same kind."""
    theta, v, delta = x[2], x[3], x[4]
    rhs = [v * lib.cos(theta), v * lib.sin(theta), v * lib.tan(delta) / wheelbase, u[0], u[1]]
    if lib is np:
        return np.array(rhs, dtype=float)
    return lib.vertcat(*rhs)


def step(x, u, dt, wheelbase, *, integrator: str = "rk4", substeps: int = 1, lib=np):
    """One sampling interval of length ``dt`` [s] with zero-order-hold control, split into
    ``substeps`` explicit ``integrator`` steps (``"rk4"`` classic Runge-Kutta 4, ``"euler"``)."""
    if integrator not in INTEGRATORS:
        raise ValueError(f"unknown integrator {integrator!r}; known: {', '.join(INTEGRATORS)}")
    f: Callable = lambda z: bicycle_rhs(z, u, wheelbase, lib)  # noqa: E731
    h = dt / substeps
    for _ in range(substeps):
        if integrator == "euler":
            x = x + h * f(x)
        else:
            k1 = f(x)
            k2 = f(x + 0.5 * h * k1)
            k3 = f(x + 0.5 * h * k2)
            k4 = f(x + h * k3)
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


def simulate(x0, controls, dt: float, wheelbase: float, *, integrator: str = "rk4", substeps: int = 1) -> np.ndarray:
    """Roll out ``controls`` ``(K, 2)`` from ``x0`` (5,) with constant ``dt``; returns ``(K + 1, 5)``."""
    xs = [np.asarray(x0, dtype=float)]
    for u in np.asarray(controls, dtype=float):
        xs.append(step(xs[-1], u, dt, wheelbase, integrator=integrator, substeps=substeps))
    return np.array(xs)


def turning_radius(delta: float, wheelbase: float) -> float:
    """Radius of the circle the reference point follows at constant steering angle ``delta``. [m]"""
    return wheelbase / np.tan(delta)
