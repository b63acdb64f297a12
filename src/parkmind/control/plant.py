"""The execution plant: rear-axle kinematic bicycle with actuator saturation, RK4-integrated.

State ``(x, y, theta, v, delta)`` [m, m, rad, m/s, rad], controls ``(a, steer_rate)``
[m/s^2, rad/s] held constant over one control period ``dt`` (paper eq. 7)::

    x' = v cos(theta), y' = v sin(theta), theta' = v tan(delta + bias) / L, v' = a, delta' = steer_rate

``delta + bias`` is clipped to ``+-max_steer`` (a steering misalignment, see
:mod:`parkmind.control.disturbances`). The actuators (:func:`saturate`) keep the controls and the
state within the limits exactly, because ``v`` and ``delta`` are linear in time over a period:

* ``|a| <= max_accel`` and ``|steer_rate| <= max_steer_rate``;
* ``|delta| <= vehicle.max_steer``;
* speed: in the current gear the speed stays in ``[0, cap]`` (forward) or ``[-cap, 0]``
  (reverse), ``cap = min(cruise_speed, vehicle.max_speed)``: braking stops the car at 0 but
  cannot drive it backwards, and the drive cannot exceed the cap.
"""

from __future__ import annotations

import math


def saturate(
    v: float,
    delta: float,
    a: float,
    steer_rate: float,
    *,
    direction: int,
    dt: float,
    max_accel: float,
    max_steer_rate: float,
    max_steer: float,
    speed_cap: float,
) -> tuple[float, float]:
    """Executed ``(a, steer_rate)`` for commanded ones (see module docstring)."""
    lo, hi = (0.0, speed_cap) if direction > 0 else (-speed_cap, 0.0)
    a = min(max(a, -max_accel), max_accel)
    a = min(max(a, (lo - v) / dt), (hi - v) / dt)
    w = min(max(steer_rate, -max_steer_rate), max_steer_rate)
    w = min(max(w, (-max_steer - delta) / dt), (max_steer - delta) / dt)
    return a, w


def _rhs(state, a, w, wheelbase, bias, max_steer):
    x, y, th, v, d = state
    de = min(max(d + bias, -max_steer), max_steer)
    return (v * math.cos(th), v * math.sin(th), v * math.tan(de) / wheelbase, a, w)


def step(state, a: float, w: float, *, dt: float, substeps: int, wheelbase: float, max_steer: float, bias: float = 0.0):
    """State after one control period (classic RK4, ``substeps`` equal substeps)."""
    h = dt / substeps
    z = tuple(state)
    for _ in range(substeps):
        k1 = _rhs(z, a, w, wheelbase, bias, max_steer)
        k2 = _rhs(tuple(zi + 0.5 * h * ki for zi, ki in zip(z, k1)), a, w, wheelbase, bias, max_steer)
        k3 = _rhs(tuple(zi + 0.5 * h * ki for zi, ki in zip(z, k2)), a, w, wheelbase, bias, max_steer)
        k4 = _rhs(tuple(zi + h * ki for zi, ki in zip(z, k3)), a, w, wheelbase, bias, max_steer)
        z = tuple(zi + (h / 6.0) * (p + 2.0 * q + 2.0 * r + s) for zi, p, q, r, s in zip(z, k1, k2, k3, k4))
    # v and delta are linear in time: use the exact values (no round-off drift past a limit)
    return (z[0], z[1], z[2], state[3] + a * dt, state[4] + w * dt)
