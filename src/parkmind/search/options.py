"""Options and result of the Hybrid A* planner (frozen dataclasses; unknown keys are rejected)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal, Mapping

import numpy as np

from parkmind.search.pieces import Piece
from parkmind.trajectory import Trajectory

Status = Literal[
    "found", "no_path", "budget_exhausted", "start_in_collision", "goal_in_collision",
    "unsupported_vehicle", "trajectory_failed",
]
Transition = Literal["rolling", "stop"]


@dataclass(frozen=True, slots=True)
class HybridAStarOptions:
    """Parameters of :func:`parkmind.search.plan_hybrid_astar`; see docs/hybrid-astar.md.

    Costs are in metres of path: a primitive of length l costs ``l`` (times ``reverse_penalty`` in
    reverse) ``+ steer_penalty * l * |delta| / max_steer``; switching gear adds
    ``gear_change_penalty``, changing the steering adds ``steer_change_penalty * |d delta| / max_steer``.
    """

    xy_resolution: float = 0.3  # [m] cell size of the (x, y, theta) lattice and of the 2-D heuristic grid
    heading_bins: int = 72  # [-] heading cells (5 deg)
    primitive_length: float = 1.0  # [m] arc length of one motion primitive (> xy_resolution * sqrt 2)
    n_steer: int = 5  # [-] steering angles, evenly in [-max_steer, max_steer]; odd, so straight is one
    reverse_penalty: float = 1.5  # [-] factor on reverse arc length (>= 1)
    gear_change_penalty: float = 3.0  # [m] per change of gear
    steer_penalty: float = 0.2  # [m/m] per metre at full steering
    steer_change_penalty: float = 0.5  # [m] per full-range steering change between primitives
    heuristic_weight: float = 3.0  # [-] f = g + w * max(Reeds-Shepp, holonomic) (weighted A*: speed over optimality)
    analytic_interval: int = 5  # [-] Reeds-Shepp shot at least every this many expansions ...
    analytic_scale: float = 2.0  # [m] ... and every ceil(h_RS / analytic_scale) expansions when closer
    analytic_candidates: int = 2  # [-] shortest Reeds-Shepp words tried per analytic expansion
    safety_margin: float = 0.02  # [m] clearance kept between the swept footprint and the scene
    collision_step: float = 0.1  # [m] reference-point spacing of the collision samples
    time_budget: float = 10.0  # [s] wall-clock budget of the search
    max_expansions: int = 100_000  # [-] budget in expanded nodes
    speed_limit: float | None = None  # [m/s] cruise speed of the trajectory (None: vehicle.max_speed)
    knot_spacing: float = 0.1  # [m] largest reference-point travel between trajectory knots
    transition: Transition = "rolling"  # steering changes inside a gear: blended while rolling, or stop-and-steer
    blend_length: float = 0.5  # [m] longest curvature blend of a rolling transition
    exact_check: bool = True  # final shapely footprint check of every trajectory knot (safety net)
    rotation_weight: float = 0.5  # [m/rad] cost of rotating in place (platforms that turn in place only)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("transition", "exact_check", "speed_limit"):
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"HybridAStarOptions.{f.name} must be a finite number, got {value!r}")
        for name in ("heading_bins", "n_steer", "analytic_interval", "analytic_candidates", "max_expansions"):
            if not isinstance(getattr(self, name), int) or getattr(self, name) < 1:
                raise ValueError(f"HybridAStarOptions.{name} must be an integer >= 1, got {getattr(self, name)!r}")
        if self.n_steer < 3 or self.n_steer % 2 == 0:
            raise ValueError(f"HybridAStarOptions.n_steer must be odd and >= 3 (straight included), got {self.n_steer}")
        for name in ("xy_resolution", "primitive_length", "heuristic_weight", "analytic_scale", "collision_step",
                     "time_budget", "knot_spacing", "blend_length"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"HybridAStarOptions.{name} must be > 0, got {getattr(self, name)}")
        for name in ("gear_change_penalty", "steer_penalty", "steer_change_penalty", "safety_margin", "rotation_weight"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"HybridAStarOptions.{name} must be >= 0, got {getattr(self, name)}")
        if self.reverse_penalty < 1.0:
            raise ValueError(f"HybridAStarOptions.reverse_penalty must be >= 1, got {self.reverse_penalty}")
        if self.primitive_length <= self.xy_resolution * math.sqrt(2.0):
            raise ValueError(
                f"HybridAStarOptions.primitive_length ({self.primitive_length} m) must exceed the cell diagonal "
                f"({self.xy_resolution * math.sqrt(2.0):.3f} m), or children stay in their parent's cell")
        if self.transition not in ("rolling", "stop"):
            raise ValueError(f"HybridAStarOptions.transition must be 'rolling' or 'stop', got {self.transition!r}")
        if not isinstance(self.exact_check, bool):
            raise ValueError(f"HybridAStarOptions.exact_check must be a bool, got {self.exact_check!r}")
        if self.speed_limit is not None and not (
            isinstance(self.speed_limit, (int, float)) and not isinstance(self.speed_limit, bool)
            and math.isfinite(self.speed_limit) and self.speed_limit > 0.0
        ):
            raise ValueError(
                f"HybridAStarOptions.speed_limit must be None or a number > 0 [m/s], got {self.speed_limit!r}")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "HybridAStarOptions":
        """Build from a config mapping; unknown keys raise ``TypeError`` listing the allowed ones."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise TypeError(f"unknown HybridAStarOptions key(s) {unknown}; allowed: {sorted(known)}")
        return cls(**dict(data))

    def with_(self, **changes: Any) -> "HybridAStarOptions":
        """A copy with some fields changed (unknown keys raise ``TypeError``)."""
        return replace(self, **changes)


@dataclass(frozen=True, eq=False)
class HybridAStarResult:
    """Outcome of one search. On failure the arrays are empty and ``trajectory`` is None.

    ``path (K, 3)`` samples the searched pieces every <= ``collision_step`` (the exact arcs),
    ``directions (K,)`` (+1 / -1) and ``steering (K,)`` [rad] are those of the motion leaving knot k
    (the last knot repeats), ``gear_segments`` are inclusive knot ranges ``(first, last)`` of each
    gear, consecutive ranges sharing the cusp knot. ``trajectory`` is the time-parametrised,
    dynamically consistent trajectory (its ``segment`` numbers the gears like ``gear_segments``;
    with rolling transitions its poses deviate from ``path`` by millimetres, see
    :mod:`parkmind.search.timing`). ``transition`` tells which transitions it uses: ``'rolling'``,
    ``'stop'`` or ``'mixed'``. For a platform that turns in place (:mod:`parkmind.search.in_place`)
    ``steering`` is zero, ``pieces`` are the translations (curvature set, steer 0) and
    ``in_place_rotation`` [rad] sums the rotations in place. ``time`` [s] is the whole call, ``search_time`` [s] the search.
    """

    success: bool
    status: Status
    message: str
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    directions: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    steering: np.ndarray = field(default_factory=lambda: np.zeros(0))
    gear_segments: tuple[tuple[int, int], ...] = ()
    trajectory: Trajectory | None = None
    pieces: tuple[Piece, ...] = ()
    expansions: int = 0
    time: float = 0.0  # [s]
    search_time: float = 0.0  # [s]
    transition: str = ""
    in_place_rotation: float = 0.0  # [rad] total rotation in place (platforms that turn in place)

    @property
    def path_length(self) -> float:
        """Arc length [m] of the searched path."""
        return float(sum(p.length for p in self.pieces))

    @property
    def gear_changes(self) -> int:
        return max(0, len(self.gear_segments) - 1)
