"""The differential-drive robot: a unicycle with acceleration controls (paper §IV-C).

State ``[x, y, theta, v, omega]`` (m, m, rad, m/s, rad/s), control ``[a, yaw_accel]`` (m/s^2,
rad/s^2); no parameters::

    x' = v cos(theta),  y' = v sin(theta),  theta' = omega,  v' = a,  omega' = yaw_accel

Limits from the vehicle: ``|v| <= max_speed``, ``|omega| <= max_yaw_rate``, ``|a| <= max_accel``,
``|yaw_accel| <= max_yaw_accel``. Rotation in place (``v = 0``, ``omega != 0``) is allowed in
either mode: a mode only fixes the sign of the translation speed ``v``.
"""

from __future__ import annotations

import math

import numpy as np

from parkmind.kinematics.base import KinematicModel, Limit, travelled

TURN_BUDGET = 0.02  # [m] excursion a turn between two knots may cause (half the OCP's 0.04 m inter-knot budget)


class DiffDrive(KinematicModel):
    name = "diffdrive"
    state_names = ("x", "y", "theta", "v", "omega")
    state_units = ("m", "m", "rad", "m/s", "rad/s")
    control_names = ("a", "yaw_accel")
    control_units = ("m/s^2", "rad/s^2")
    parameter_names = ()
    guess_families = ("rotate-translate-rotate", "hermite")
    stage_terms = (("u", 0, "w_a"), ("u", 1, "w_yaw_accel"), ("x", 4, "w_yaw_rate"), ("x", 3, "w_v"))
    turns_in_place = True
    tracking = "unicycle"
    curvature_source = "heading"
    description = "unicycle with acceleration controls; (v, omega) and acceleration limits; turns in place"

    def parameters(self, vehicle) -> tuple[float, ...]:
        return ()

    def rhs(self, x, u, params, lib=np):
        rhs = [x[3] * lib.cos(x[2]), x[3] * lib.sin(x[2]), x[4], u[0], u[1]]
        if lib is np:
            return np.array(rhs, dtype=float)
        return lib.vertcat(*rhs)

    def rhs_batch(self, z: np.ndarray, u: np.ndarray, params) -> np.ndarray:
        out = np.empty_like(z)
        out[:, 0] = z[:, 3] * np.cos(z[:, 2])
        out[:, 1] = z[:, 3] * np.sin(z[:, 2])
        out[:, 2] = z[:, 4]
        out[:, 3] = u[:, 0]
        out[:, 4] = u[:, 1]
        return out

    def state_bounds(self, vehicle):
        inf = np.inf
        return (np.array([-inf, -inf, -inf, -vehicle.max_speed, -vehicle.max_yaw_rate]),
                np.array([inf, inf, inf, vehicle.max_speed, vehicle.max_yaw_rate]))

    def control_bounds(self, vehicle):
        hi = np.array([vehicle.max_accel, vehicle.max_yaw_accel])
        return -hi, hi

    def limits(self, vehicle):
        return (
            Limit("speed_limit", "v", vehicle.max_speed, "m/s"),
            Limit("accel_limit", "a", vehicle.max_accel, "m/s^2", control=True),
            Limit("yaw_rate_limit", "omega", vehicle.max_yaw_rate, "rad/s", label="yaw rate"),
            Limit("yaw_accel_limit", "yaw_accel", vehicle.max_yaw_accel, "rad/s^2", control=True),
        )

    def interval_rates(self, x, lib=np) -> list:
        return [x[3, :], x[4, :]]

    def interval_steps(self, vehicle, max_step: float) -> tuple[float, ...]:
        return (float(max_step), self.max_turn_step(vehicle, TURN_BUDGET))

    @staticmethod
    def circumradius(vehicle) -> float:
        return math.hypot(max(vehicle.rear_overhang, vehicle.length - vehicle.rear_overhang), 0.5 * vehicle.width)

    def max_turn_step(self, vehicle, budget: float) -> float:
        """Heading change per interval [rad] for which the rotation part of
        :meth:`excursion_bound` (about ``r dtheta^2 / 2``, ``r`` the circumradius) stays within
        ``budget`` [m]: ``sqrt(2 budget / r)``, at most 0.5 rad."""
        return min(0.5, math.sqrt(2.0 * budget / self.circumradius(vehicle)))

    def max_step_for_budget(self, vehicle, budget: float, cap: float, bulge_factor: float) -> float:
        """Translation alone keeps the swept footprint inside the hull; a simultaneous turn is
        bounded separately (:meth:`interval_steps`): half the cap leaves room for both."""
        return 0.5 * cap

    def excursion_bound(self, vehicle, X, U, dt: float) -> np.ndarray:
        """A corner ``q`` (body frame) moves with ``R(theta) w``, ``w = (v - omega q_y, omega q_x)``
        linear in time (``v``, ``omega`` are): its path has length ``l_q <= dt max(|w_0|, |w_1|)``
        and its direction turns by at most ``beta = TV(theta) + angle(w_0, w_1)``, so it stays
        within ``l_q sin(min(beta, pi/2)) / 2`` of its chord."""
        X = np.asarray(X, dtype=float)
        v0, v1, om0, om1 = X[:-1, 3], X[1:, 3], X[:-1, 4], X[1:, 4]
        tv_theta = travelled(om0, om1, dt)
        out = np.zeros(len(X) - 1)
        for qx, qy in self.body_corners(vehicle):
            w0 = np.stack([v0 - om0 * qy, om0 * qx], axis=1)
            w1 = np.stack([v1 - om1 * qy, om1 * qx], axis=1)
            n0, n1 = np.linalg.norm(w0, axis=1), np.linalg.norm(w1, axis=1)
            cos = np.sum(w0 * w1, axis=1) / np.maximum(n0 * n1, 1e-300)
            dpsi = np.where((n0 < 1e-12) | (n1 < 1e-12), 0.0, np.arccos(np.clip(cos, -1.0, 1.0)))
            beta = np.minimum(tv_theta + dpsi, 0.5 * math.pi)
            l_q = dt * np.maximum(n0, n1)
            out = np.maximum(out, 0.5 * l_q * np.sin(beta))
        return out

    def yaw_rate_bound(self, z0, u, dt, vehicle):
        return np.maximum(np.abs(z0[:, 4]), np.abs(z0[:, 4] + u[:, 1] * dt))

    def curvature(self, trajectory, vehicle) -> np.ndarray:
        """``omega / v`` at the knots; NaN where the robot does not translate (|v| < 1 mm/s)."""
        v = np.asarray(trajectory.v, dtype=float)
        out = np.full(len(v), np.nan)
        moving = np.abs(v) >= 1.0e-3
        out[moving] = np.asarray(trajectory.omega, dtype=float)[moving] / v[moving]
        return out
