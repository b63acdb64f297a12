"""Vehicle parameters (frozen, with units) and the presets ``sedan``, ``tpcap`` and ``diffdrive``.

Reference point: the rear-axle midpoint for car-like vehicles (the paper's convention), the
midpoint between the drive wheels for the differential-drive robot. The footprint is the
rectangle from ``-rear_overhang`` to ``length - rear_overhang`` along the heading and
``+-width/2`` across it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from parkmind.errors import SceneFormatError, UnknownPresetError
from parkmind.kinematics.registry import get_model, known_models

Kinematics = str  # a registered kinematic model name (parkmind.kinematics): "bicycle", "diffdrive", ...

MIN_DIMENSION = 1.0e-3  # [m] smallest length, width, wheelbase, turning radius accepted
MAX_DIMENSION = 100.0  # [m] largest length, width, wheelbase, turning radius accepted
MAX_RATE = 1.0e3  # [m/s, m/s^2, rad/s] largest speed, acceleration and rate limits accepted
STEER_RADIUS_TOL = 1.0e-3  # [-] relative disagreement allowed between max_steer and min_turning_radius


@dataclass(frozen=True, slots=True)
class VehicleParams:
    """Geometry and actuation limits of a vehicle.

    For ``kinematics == "bicycle"`` the steering limit follows from the minimum rear-axle
    turning radius: ``tan(max_steer) = wheelbase / min_turning_radius``. For ``"diffdrive"``
    the robot turns in place (``min_turning_radius = 0``), ``wheelbase`` is the track width
    between the drive wheels and ``max_yaw_rate`` bounds the rotation speed.
    """

    length: float  # [m] bumper to bumper
    width: float  # [m]
    wheelbase: float  # [m] (track width for diffdrive)
    rear_overhang: float  # [m] rear bumper to reference point
    min_turning_radius: float  # [m] of the reference point; 0 for in-place turning
    max_speed: float = 2.0  # [m/s] |v|
    max_accel: float = 1.0  # [m/s^2] |a|
    max_steer_rate: float = 0.7  # [rad/s] |omega_delta|
    max_yaw_rate: float = 1.0  # [rad/s] |omega| (diffdrive only)
    max_yaw_accel: float = 2.0  # [rad/s^2] |d omega / dt| (diffdrive only)
    kinematics: Kinematics = "bicycle"
    name: str = "custom"

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("kinematics", "name"):
                continue
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
                raise SceneFormatError(f"must be a finite number, got {value!r}", field=f"vehicle.{f.name}")
            object.__setattr__(self, f.name, float(value))
        if self.kinematics not in known_models():
            raise SceneFormatError(
                f"must be one of {', '.join(repr(m) for m in known_models())}, got {self.kinematics!r}",
                field="vehicle.kinematics",
            )
        positive = ["length", "width", "wheelbase", "max_speed", "max_accel"]
        positive += ["max_yaw_rate", "max_yaw_accel"] if self.turns_in_place else ["max_steer_rate", "min_turning_radius"]
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise SceneFormatError(f"must be > 0, got {getattr(self, name)}", field=f"vehicle.{name}")
        if not 0.0 <= self.rear_overhang < self.length:
            raise SceneFormatError(
                f"must lie in [0, length={self.length}), got {self.rear_overhang}", field="vehicle.rear_overhang"
            )
        if self.min_turning_radius < 0.0:
            raise SceneFormatError("must be >= 0", field="vehicle.min_turning_radius")
        for name in ("length", "width", "wheelbase") + (() if self.turns_in_place else ("min_turning_radius",)):
            value = getattr(self, name)
            if not MIN_DIMENSION <= value <= MAX_DIMENSION:
                raise SceneFormatError(f"must lie in [{MIN_DIMENSION}, {MAX_DIMENSION}] m, got {value!r}",
                                       field=f"vehicle.{name}")
        if self.kinematics == "bicycle" and self.rear_overhang + self.wheelbase > self.length:
            raise SceneFormatError(
                f"rear_overhang + wheelbase = {self.rear_overhang + self.wheelbase:.6g} m must not exceed the length "
                f"{self.length:.6g} m (both axles inside the body)", field="vehicle.wheelbase")
        if self.kinematics == "diffdrive" and self.wheelbase > self.width:
            raise SceneFormatError(f"the track width must not exceed the width {self.width:.6g} m, got "
                                   f"{self.wheelbase:.6g} m", field="vehicle.wheelbase")
        for name in ("max_speed", "max_accel", "max_steer_rate", "max_yaw_rate"):
            if getattr(self, name) > MAX_RATE:
                raise SceneFormatError(f"must be at most {MAX_RATE:g}, got {getattr(self, name)!r}",
                                       field=f"vehicle.{name}")

    # -- derived quantities -------------------------------------------------------------------
    @property
    def front_overhang(self) -> float:
        """Front bumper ahead of the front axle. [m] (negative if the axle is outside the body)"""
        return self.length - self.rear_overhang - self.wheelbase

    @property
    def turns_in_place(self) -> bool:
        """The vehicle's kinematic model may rotate with zero speed (``min_turning_radius = 0``)."""
        return get_model(self.kinematics).turns_in_place

    @property
    def max_steer(self) -> float:
        """Maximum steering angle of the bicycle model. [rad] (0 for models that turn in place)"""
        if self.turns_in_place:
            return 0.0
        return math.atan(self.wheelbase / self.min_turning_radius)

    @property
    def max_curvature(self) -> float:
        """Maximum path curvature of the reference point. [1/m] (inf for in-place turning)"""
        return math.inf if self.min_turning_radius == 0.0 else 1.0 / self.min_turning_radius

    @property
    def half_width(self) -> float:
        return 0.5 * self.width

    @property
    def center_offset(self) -> float:
        """Distance from the reference point forward to the footprint centre. [m]"""
        return 0.5 * self.length - self.rear_overhang

    @property
    def circumradius(self) -> float:
        """Largest distance from the reference point to a footprint corner. [m]"""
        return math.hypot(max(self.rear_overhang, self.length - self.rear_overhang), self.half_width)

    def to_dict(self) -> dict:
        """All fields; ``max_yaw_accel`` only for models that turn in place (the car's JSON, and
        so its certificates' geometry hashes, stay as they were before the field existed)."""
        d = asdict(self)
        if not self.turns_in_place:
            d.pop("max_yaw_accel")
        return d

    @classmethod
    def from_mapping(cls, data: dict, *, source: str | None = None) -> "VehicleParams":
        """Build from a JSON object; ``max_steer`` may replace ``min_turning_radius``."""
        if not isinstance(data, dict):
            raise SceneFormatError("vehicle must be a preset name or an object", source=source, field="vehicle")
        data = dict(data)
        known = {f.name for f in fields(cls)}
        if "max_steer" in data:
            steer = data.pop("max_steer")
            try:
                radius = float(data["wheelbase"]) / math.tan(float(steer))
            except (KeyError, TypeError, ValueError, ZeroDivisionError, OverflowError):
                raise SceneFormatError(
                    "max_steer needs a numeric wheelbase and a steering angle in (0, pi/2)",
                    source=source,
                    field="vehicle.max_steer",
                ) from None
            if "min_turning_radius" not in data:
                data["min_turning_radius"] = radius
            else:
                given = data["min_turning_radius"]
                ok = isinstance(given, (int, float)) and not isinstance(given, bool) and math.isfinite(given)
                if not ok or abs(float(given) - radius) > STEER_RADIUS_TOL * max(1.0, radius):
                    raise SceneFormatError(
                        f"max_steer {float(steer):.6g} rad with wheelbase {float(data['wheelbase']):.6g} m means a "
                        f"turning radius of {radius:.6g} m, but min_turning_radius is {given!r}; give one of the two, "
                        "or values that agree", source=source, field="vehicle.max_steer")
        unknown = sorted(set(data) - known)
        if unknown:
            raise SceneFormatError(
                f"unknown field(s) {unknown}; allowed: {sorted(known | {'max_steer'})}", source=source, field="vehicle"
            )
        required = ["length", "width", "wheelbase", "rear_overhang"]
        kinematics = data.get("kinematics", "bicycle")
        if kinematics in known_models() and get_model(kinematics).turns_in_place:
            data.setdefault("min_turning_radius", 0.0)
        else:
            required.append("min_turning_radius")
        missing = [name for name in required if name not in data]
        if missing:
            raise SceneFormatError(f"missing field(s) {missing}", source=source, field="vehicle")
        try:
            return cls(**data)
        except SceneFormatError as exc:
            raise SceneFormatError(exc.detail, source=source, field=exc.field) from None


# -- presets -----------------------------------------------------------------------------------
SEDAN = VehicleParams(
    name="sedan",
    length=4.50,  # [m] paper, Sec. IV
    width=1.85,  # [m] paper
    wheelbase=2.70,  # [m] paper
    rear_overhang=0.90,  # [m] not in the paper; typical of a 4.5 m sedan (front overhang 0.90 m)
    min_turning_radius=5.00,  # [m] paper (rear axle); gives max_steer = atan(2.7/5) = 0.495 rad
    max_speed=2.0,  # [m/s] parking-manoeuvre speed
    max_accel=1.0,  # [m/s^2]
    max_steer_rate=0.70,  # [rad/s] the paper's controller limit
)

TPCAP = VehicleParams(
    name="tpcap",
    length=0.96 + 2.8 + 0.929,  # [m] front overhang + wheelbase + rear overhang = 4.689
    width=1.942,  # [m]
    wheelbase=2.8,  # [m]
    rear_overhang=0.929,  # [m]
    min_turning_radius=2.8 / math.tan(0.7),  # [m] from |delta| <= 0.7 rad: 3.3326 m
    max_speed=2.5,  # [m/s]
    max_accel=1.0,  # [m/s^2]
    max_steer_rate=0.5,  # [rad/s]
)

DIFFDRIVE = VehicleParams(
    name="diffdrive",
    kinematics="diffdrive",
    length=0.80,  # [m] indoor service-robot base
    width=0.60,  # [m]
    wheelbase=0.50,  # [m] track width between the drive wheels
    rear_overhang=0.40,  # [m] reference point at the centre: it rotates in place
    min_turning_radius=0.0,  # [m] turns in place
    max_speed=0.8,  # [m/s]
    max_accel=0.8,  # [m/s^2]
    max_steer_rate=0.7,  # [rad/s] unused by diffdrive kinematics
    max_yaw_rate=1.5,  # [rad/s]
    max_yaw_accel=2.0,  # [rad/s^2]
)

PRESETS: dict[str, VehicleParams] = {v.name: v for v in (SEDAN, TPCAP, DIFFDRIVE)}


def vehicle_preset(name: str) -> VehicleParams:
    """Return a preset by name (``sedan``, ``tpcap``, ``diffdrive``)."""
    try:
        return PRESETS[name]
    except KeyError:
        raise UnknownPresetError("vehicle preset", name, list(PRESETS)) from None
