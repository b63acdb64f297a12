"""Settings of the Stanley--PID tracking controller (paper §IV, "Controller and execution").

The paper fixes the sampling time, the cruise-speed cap, the Stanley gain, the PID gains and the
acceleration and steering-rate saturations; those are the defaults here. Everything else (the
speed-profile limits, the stop and alignment tolerances, the reverse-driving heading gain, the
integration substeps) the paper leaves open; the defaults are documented in ``docs/control.md``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any, Mapping

from parkmind.errors import SceneFormatError

_BOOL_FIELDS = ("steering_feedforward", "speed_feedforward", "stop_at_reference_stops")
_INT_FIELDS = ("substeps",)
_NONNEGATIVE = ("ki", "kd", "max_lateral_accel")  # 0 is allowed (term switched off / no limit)


@dataclass(frozen=True, slots=True)
class ControllerParams:
    """Discrete Stanley (lateral) + PID (longitudinal) controller and its execution model."""

    # -- the paper's settings ----------------------------------------------------------------
    dt: float = 0.05  # [s] control period (zero-order hold)
    cruise_speed: float = 0.30  # [m/s] speed cap of the speed profile and the plant
    stanley_gain: float = 0.8  # [1/s] k of the cross-track term atan(k e / v)
    kp: float = 1.5  # [1/s] PID on the speed error (a = kp e + ki int e + kd de/dt)
    ki: float = 0.1  # [1/s^2]
    kd: float = 0.03  # [-]
    max_accel: float = 0.64  # [m/s^2] |a| saturation
    max_steer_rate: float = 0.70  # [rad/s] |d delta / dt| saturation
    # -- speed profile (curvature, steering-rate and braking limits reduce the speed) ----------
    max_lateral_accel: float = 0.5  # [m/s^2] v <= sqrt(a_lat / |kappa|); 0 disables
    profile_accel: float = 0.40  # [m/s^2] planned |dv/dt| of the profile (< max_accel: PID headroom)
    steer_rate_usage: float = 0.8  # [-] share of max_steer_rate the profile may spend on the reference steering
    min_speed: float = 0.05  # [m/s] floor of the profile inside a segment (not at the final stop)
    # -- gear segments ----------------------------------------------------------------------
    stop_at_reference_stops: bool = True  # also stop (and steer at standstill) where the reference stops in gear
    stop_distance: float = 0.01  # [m] along-track distance to a cusp/goal below which the controller brakes fully
    align_tolerance: float = 0.05  # [rad] at a segment start, wait at rest until |delta_cmd - delta| <= this
    # -- Stanley details ----------------------------------------------------------------------
    stanley_softening: float = 0.10  # [m/s] the cross-track term uses max(|v|, this) as speed
    reverse_heading_gain: float = 4.0  # [-] heading-error gain when reversing (1 in forward)
    steering_feedforward: bool = True  # add the reference steering angle at the projection
    speed_feedforward: bool = True  # add the profile's acceleration d(v^2)/ds / 2 to the PID output
    search_window: float = 1.5  # [m] arc length ahead of the progress index searched for the nearest point
    # -- plant ----------------------------------------------------------------------------------
    substeps: int = 4  # [-] RK4 substeps per control period

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            where = f"controller.{f.name}"
            if f.name in _BOOL_FIELDS:
                if not isinstance(value, bool):
                    raise SceneFormatError(f"must be true or false, got {value!r}", field=where)
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise SceneFormatError(f"must be a finite number, got {value!r}", field=where)
            if f.name in _INT_FIELDS:
                if int(value) != value or value < 1:
                    raise SceneFormatError(f"must be a positive integer, got {value!r}", field=where)
                object.__setattr__(self, f.name, int(value))
                continue
            if value < 0.0 or (value == 0.0 and f.name not in _NONNEGATIVE):
                bound = ">= 0" if f.name in _NONNEGATIVE else "> 0"
                raise SceneFormatError(f"must be {bound}, got {value!r}", field=where)
            object.__setattr__(self, f.name, float(value))
        if self.steer_rate_usage > 1.0:
            raise SceneFormatError(
                f"must lie in (0, 1], got {self.steer_rate_usage}", field="controller.steer_rate_usage"
            )
        if self.profile_accel > self.max_accel:
            raise SceneFormatError(
                f"must not exceed max_accel={self.max_accel}, got {self.profile_accel}",
                field="controller.profile_accel",
            )
        if self.min_speed > self.cruise_speed:
            raise SceneFormatError(
                f"must not exceed cruise_speed={self.cruise_speed}, got {self.min_speed}",
                field="controller.min_speed",
            )

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, source: str | None = None) -> "ControllerParams":
        """Build from a JSON object; unknown keys are an error (a typo must not fall back to a default)."""
        if not isinstance(data, Mapping):
            raise SceneFormatError("controller settings must be an object", source=source, field="controller")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise SceneFormatError(
                f"unknown field(s) {unknown}; allowed: {sorted(known)}", source=source, field="controller"
            )
        try:
            return cls(**dict(data))
        except SceneFormatError as exc:
            raise SceneFormatError(exc.detail, source=source, field=exc.field) from None
