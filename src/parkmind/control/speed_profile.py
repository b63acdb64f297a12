"""Speed profile ``v(s)`` along one gear segment: cap, curvature, steering-rate and braking limits.

At each knot of the segment (rear-axle arc length ``s``) the speed is bounded by

* the cap ``min(cruise_speed, vehicle.max_speed)``;
* lateral acceleration: ``v <= sqrt(max_lateral_accel / |kappa|)``, ``kappa = tan(delta_ref) / L``;
* steering rate: following the reference steering needs ``|d delta/dt| = |d delta/ds| v``, so
  ``v <= steer_rate_usage * max_steer_rate / |d delta/ds|`` (chord differences, the larger of the
  two chords at a knot; the exact form of the paper's "v <= omega_max / |d kappa/ds|" bound, since
  ``d delta/ds = L (d kappa/ds) / (1 + (L kappa)^2)``);

floored at ``min_speed`` (so a steering step in the reference slows the car down but does not
stall it). A forward pass from ``min_speed`` at the segment start and a backward pass from 0 at
the segment end (the cusp or the goal) then limit ``|d(v^2)/ds| <= 2 profile_accel``. The profile
is stored as ``v^2`` at the knots and interpolated linearly in ``s``, which is exactly constant
acceleration between knots (so the final approach is the braking curve ``v = sqrt(2 a d)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from parkmind.control.params import ControllerParams
from parkmind.control.reference import SegmentPath
from parkmind.scene.vehicle import VehicleParams


@dataclass(frozen=True, eq=False)
class SpeedProfile:
    """``v^2`` [m^2/s^2] at the knots ``s`` [m] of one segment (speeds are magnitudes)."""

    s: np.ndarray
    v2: np.ndarray
    limit: np.ndarray  # [m/s] the pointwise bound before the acceleration passes

    @property
    def speed(self) -> np.ndarray:
        """Profile speed at the knots. [m/s]"""
        return np.sqrt(self.v2)

    def target(self, s: float) -> tuple[float, float]:
        """``(v, a_ff)``: profile speed [m/s] and its acceleration ``(1/2) d(v^2)/ds`` [m/s^2] at
        arc length ``s`` (clamped to the segment)."""
        length = float(self.s[-1])
        sc = min(max(s, 0.0), length)
        k = int(np.searchsorted(self.s, sc, side="right")) - 1
        k = min(max(k, 0), len(self.s) - 2)
        ds = self.s[k + 1] - self.s[k]
        slope = (self.v2[k + 1] - self.v2[k]) / ds
        v2 = self.v2[k] + slope * (sc - self.s[k])
        return float(np.sqrt(max(v2, 0.0))), float(0.5 * slope)

    def duration(self) -> float:
        """Time to drive the profile exactly (constant acceleration per chord). [s]"""
        v = self.speed
        ds = np.diff(self.s)
        return float(np.sum(2.0 * ds / np.maximum(v[:-1] + v[1:], 1e-9)))


def speed_profile(path: SegmentPath, params: ControllerParams, vehicle: VehicleParams) -> SpeedProfile:
    """The speed profile of one gear segment (see module docstring)."""
    s = path.s
    ds = np.diff(s)
    cap = min(params.cruise_speed, vehicle.max_speed)
    limit = np.full(len(s), cap)
    if params.max_lateral_accel > 0.0:
        kappa = np.abs(np.tan(path.delta)) / vehicle.wheelbase
        with np.errstate(divide="ignore", over="ignore"):
            limit = np.minimum(limit, np.sqrt(params.max_lateral_accel / kappa))
    rate = np.abs(np.diff(path.delta)) / ds  # [rad/m] per chord
    knot_rate = np.maximum(np.concatenate([[0.0], rate]), np.concatenate([rate, [0.0]]))
    with np.errstate(divide="ignore", over="ignore"):
        limit = np.minimum(limit, params.steer_rate_usage * params.max_steer_rate / knot_rate)
    limit = np.maximum(limit, params.min_speed)

    v2 = limit**2
    two_a = 2.0 * params.profile_accel
    v2[0] = min(v2[0], params.min_speed**2)
    for k in range(1, len(s)):  # accelerate
        v2[k] = min(v2[k], v2[k - 1] + two_a * ds[k - 1])
    v2[-1] = 0.0
    for k in range(len(s) - 2, -1, -1):  # brake
        v2[k] = min(v2[k], v2[k + 1] + two_a * ds[k])
    return SpeedProfile(s=s.copy(), v2=v2, limit=limit)
