"""Planar poses of the vehicle reference point (rear-axle midpoint for cars)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def wrap_angle(angle):
    """Principal value of an angle (or array of angles) in [-pi, pi). [rad]"""
    if np.isscalar(angle):
        return (float(angle) + math.pi) % (2.0 * math.pi) - math.pi
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


@dataclass(frozen=True, slots=True)
class Pose:
    """A pose ``(x, y, theta)``: position in metres, heading in radians (counter-clockwise from +x)."""

    x: float  # [m]
    y: float  # [m]
    theta: float  # [rad]

    def __post_init__(self) -> None:
        for name in ("x", "y", "theta"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"pose {name} must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))

    @classmethod
    def from_seq(cls, seq) -> "Pose":
        x, y, theta = (float(v) for v in seq)
        return cls(x, y, theta)

    def as_array(self) -> np.ndarray:
        return np.array([self.x, self.y, self.theta])

    def as_list(self) -> list[float]:
        return [self.x, self.y, self.theta]

    def translated(self, dx: float, dy: float) -> "Pose":
        return Pose(self.x + dx, self.y + dy, self.theta)

    def distance_to(self, other: "Pose") -> float:
        """Euclidean distance between the two positions. [m]"""
        return math.hypot(self.x - other.x, self.y - other.y)

    def heading_error(self, other: "Pose") -> float:
        """Absolute wrapped heading difference. [rad]"""
        return abs(wrap_angle(self.theta - other.theta))
