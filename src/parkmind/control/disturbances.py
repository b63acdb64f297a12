"""Optional, seeded execution disturbances (all off by default).

* ``initial_offset`` ``(longitudinal [m], lateral [m], heading [rad])``: the car starts displaced
  from the reference's first pose, in that pose's body frame (lateral > 0 = to the left), plus a
  Gaussian draw with standard deviations ``initial_offset_std`` (same order and units);
* ``steering_bias`` [rad]: constant misalignment; the road wheels point at ``delta + bias``
  (clipped to the steering limit) while the controller measures ``delta``;
* ``accel_noise_std`` [m/s^2], ``steer_rate_noise_std`` [rad/s]: white Gaussian noise added to
  the commanded acceleration and steering rate, held over each control period, *before* the
  actuator saturation (so the executed controls still respect every limit).

All random draws come from ``numpy.random.default_rng(seed)``: the initial-offset draw first,
then per control period one acceleration and one steering-rate draw (only for nonzero stds).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any, Mapping

import numpy as np

from parkmind.errors import SceneFormatError


def _triple(value: Any, where: str) -> tuple[float, float, float]:
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise SceneFormatError(f"must be three numbers, got {value!r}", field=where) from None
    if len(out) != 3 or not all(math.isfinite(v) for v in out):
        raise SceneFormatError(f"must be three finite numbers, got {value!r}", field=where)
    return out  # type: ignore[return-value]


@dataclass(frozen=True, slots=True)
class Disturbances:
    """Execution disturbances; see the module docstring for units and conventions."""

    initial_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # [m, m, rad] body frame
    initial_offset_std: tuple[float, float, float] = (0.0, 0.0, 0.0)  # [m, m, rad]
    steering_bias: float = 0.0  # [rad]
    accel_noise_std: float = 0.0  # [m/s^2]
    steer_rate_noise_std: float = 0.0  # [rad/s]
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "initial_offset", _triple(self.initial_offset, "disturbances.initial_offset"))
        std = _triple(self.initial_offset_std, "disturbances.initial_offset_std")
        if min(std) < 0.0:
            raise SceneFormatError(f"must be >= 0, got {std}", field="disturbances.initial_offset_std")
        object.__setattr__(self, "initial_offset_std", std)
        for name in ("steering_bias", "accel_noise_std", "steer_rate_noise_std"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise SceneFormatError(f"must be a finite number, got {value!r}", field=f"disturbances.{name}")
            if name != "steering_bias" and value < 0.0:
                raise SceneFormatError(f"must be >= 0, got {value!r}", field=f"disturbances.{name}")
            object.__setattr__(self, name, float(value))
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise SceneFormatError(f"must be a non-negative integer, got {self.seed!r}", field="disturbances.seed")

    @property
    def is_nominal(self) -> bool:
        """True if every disturbance is off."""
        return (
            self.initial_offset == (0.0, 0.0, 0.0)
            and self.initial_offset_std == (0.0, 0.0, 0.0)
            and self.steering_bias == 0.0
            and self.accel_noise_std == 0.0
            and self.steer_rate_noise_std == 0.0
        )

    def rng(self) -> np.random.Generator:
        return np.random.default_rng(self.seed)

    def draw_initial_offset(self, rng: np.random.Generator) -> tuple[float, float, float]:
        """Fixed offset plus the Gaussian draw (no draw if all stds are 0)."""
        if self.initial_offset_std == (0.0, 0.0, 0.0):
            return self.initial_offset
        noise = rng.normal(0.0, 1.0, 3) * np.asarray(self.initial_offset_std)
        return tuple(float(a + b) for a, b in zip(self.initial_offset, noise))  # type: ignore[return-value]

    def to_dict(self) -> dict:
        d = asdict(self)
        d["initial_offset"] = list(self.initial_offset)
        d["initial_offset_std"] = list(self.initial_offset_std)
        return d

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, source: str | None = None) -> "Disturbances":
        """Build from a JSON object; unknown keys are an error."""
        if not isinstance(data, Mapping):
            raise SceneFormatError("disturbances must be an object", source=source, field="disturbances")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise SceneFormatError(
                f"unknown field(s) {unknown}; allowed: {sorted(known)}", source=source, field="disturbances"
            )
        try:
            return cls(**dict(data))
        except SceneFormatError as exc:
            raise SceneFormatError(exc.detail, source=source, field=exc.field) from None
