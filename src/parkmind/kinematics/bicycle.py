"""The rear-axle kinematic bicycle of the paper (eq. 7): the car.

State ``[x, y, theta, v, delta]`` (m, m, rad, m/s, rad), control ``[a, steer_rate]`` (m/s^2,
rad/s), parameter the wheelbase ``L`` [m]::

    x' = v cos(theta),  y' = v sin(theta),  theta' = v tan(delta) / L,  v' = a,  delta' = steer_rate
"""

from __future__ import annotations

import math

import numpy as np

from parkmind.kinematics.base import KinematicModel, Limit, travelled

STEER_CAP = math.pi / 2 - 1e-3  # [rad] |delta| used to bound the yaw rate when steering is absurd


class Bicycle(KinematicModel):
    name = "bicycle"
    state_names = ("x", "y", "theta", "v", "delta")
    state_units = ("m", "m", "rad", "m/s", "rad")
    control_names = ("a", "steer_rate")
    control_units = ("m/s^2", "rad/s")
    parameter_names = ("wheelbase",)
    guess_families = ("dubins", "hermite")
    stage_terms = (("u", 0, "w_a"), ("u", 1, "w_steer_rate"), ("x", 4, "w_delta"), ("x", 3, "w_v"))
    turns_in_place = False
    tracking = "stanley-pid"
    description = "rear-axle kinematic bicycle (paper eq. 7); steering angle and rate limits"

    def parameters(self, vehicle) -> tuple[float, ...]:
        return (float(vehicle.wheelbase),)

    def rhs(self, x, u, params, lib=np):
        wheelbase = params[0]
        theta, v, delta = x[2], x[3], x[4]
        rhs = [v * lib.cos(theta), v * lib.sin(theta), v * lib.tan(delta) / wheelbase, u[0], u[1]]
        if lib is np:
            return np.array(rhs, dtype=float)
        return lib.vertcat(*rhs)

    def rhs_batch(self, z: np.ndarray, u: np.ndarray, params) -> np.ndarray:
        theta, v, delta = z[:, 2], z[:, 3], z[:, 4]
        out = np.empty_like(z)
        out[:, 0] = v * np.cos(theta)
        out[:, 1] = v * np.sin(theta)
        out[:, 2] = v * np.tan(delta) / params[0]
        out[:, 3] = u[:, 0]
        out[:, 4] = u[:, 1]
        return out

    def state_bounds(self, vehicle):
        inf = np.inf
        return (np.array([-inf, -inf, -inf, -vehicle.max_speed, -vehicle.max_steer]),
                np.array([inf, inf, inf, vehicle.max_speed, vehicle.max_steer]))

    def control_bounds(self, vehicle):
        hi = np.array([vehicle.max_accel, vehicle.max_steer_rate])
        return -hi, hi

    def limits(self, vehicle):
        return (
            Limit("speed_limit", "v", vehicle.max_speed, "m/s"),
            Limit("accel_limit", "a", vehicle.max_accel, "m/s^2", control=True),
            Limit("steer_limit", "delta", vehicle.max_steer, "rad"),
            Limit("steer_rate_limit", "steer_rate", vehicle.max_steer_rate, "rad/s", control=True),
        )

    def max_step_for_budget(self, vehicle, budget: float, cap: float, bulge_factor: float) -> float:
        """On the inner side of a turn the hull exceeds the swept footprint by at most
        ``k kappa_max step`` with ``k = a b / (a + b)`` (``a``, ``b`` the rear and front overhang of
        the body from the rear axle)."""
        a, b = vehicle.rear_overhang, vehicle.length - vehicle.rear_overhang
        k = bulge_factor * a * b / (a + b) * vehicle.max_curvature
        return min(cap, budget / k if k > 0 else cap)

    def excursion_bound(self, vehicle, X, U, dt: float) -> np.ndarray:
        """For constant controls ``(a, steer_rate)`` (``v``, ``delta`` linear in time). A corner
        ``q`` (body frame) moves with velocity ``v R(theta) w(kappa)``, ``w = (1 - kappa q_y,
        kappa q_x)``, ``kappa = tan(delta) / L``; its path has length ``l_q <= l_ref max|w|``
        and, while ``v`` keeps its sign, a direction within ``beta = |dtheta| + |dpsi|`` of its
        chord (``psi = atan2(kappa q_x, 1 - kappa q_y)``), so it stays within
        ``l_q sin(min(beta, pi/2)) / 2`` of the chord; if ``v`` changes sign, ``l_q / 2``."""
        X, U = np.asarray(X, dtype=float), np.asarray(U, dtype=float)
        L = vehicle.wheelbase
        v0, v1 = X[:-1, 3], X[1:, 3]
        flip = v0 * v1 < 0.0
        l_ref = travelled(v0, v1, dt)
        k0, k1 = np.tan(X[:-1, 4]) / L, np.tan(X[1:, 4]) / L
        k_abs = np.maximum(np.abs(k0), np.abs(k1))
        out = np.zeros(len(U))
        for qx, qy in self.body_corners(vehicle):
            w0, w1 = np.hypot(1.0 - k0 * qy, k0 * qx), np.hypot(1.0 - k1 * qy, k1 * qx)  # |w| convex in kappa
            l_q = l_ref * np.maximum(w0, w1)
            dpsi = np.abs(np.arctan2(k1 * qx, 1.0 - k1 * qy) - np.arctan2(k0 * qx, 1.0 - k0 * qy))
            beta = np.minimum(l_ref * k_abs + dpsi, 0.5 * math.pi)
            e = np.where(flip, 0.5 * l_q, 0.5 * l_q * np.sin(beta))
            out = np.maximum(out, e)
        return out

    def yaw_rate_bound(self, z0, u, dt, vehicle):
        speed = np.maximum(np.abs(z0[:, 3]), np.abs(z0[:, 3] + u[:, 0] * dt))
        steer = np.maximum(np.abs(z0[:, 4]), np.abs(z0[:, 4] + u[:, 1] * dt))
        return speed * np.tan(np.minimum(steer, STEER_CAP)) / vehicle.wheelbase

    def curvature(self, trajectory, vehicle) -> np.ndarray:
        """``kappa = tan(delta) / L``: the curvature the bicycle steers."""
        return np.tan(trajectory.delta) / vehicle.wheelbase

    @staticmethod
    def turning_radius(delta: float, wheelbase: float) -> float:
        """Radius of the circle the reference point follows at constant steering ``delta``. [m]"""
        return wheelbase / np.tan(delta)
