"""Adaptive soft-constraint grounding of plan anchors (paper Algorithm 1, eqs. 3-6).

For an intermediate anchor ``p_i`` (``i < N``):

* ``rho_i``  = clearance radius of eq. (3): the largest ``rho <= rho_cap`` such that every pure
  translation of the footprint by ``|d| <= rho`` at heading ``theta_i`` stays in C_free
  (:func:`parkmind.geometry.cspace.clearance_radius`, exact; 0 if the anchor collides);
* ``r_i``    = ``max(r_min, min(eps_task, k * rho_i))`` (eq. 4);
* ``T_i``    = ``{p : |(x, y) - (x_i, y_i)| <= r_i, |wrap(theta - theta_i)| <= heading_tol}`` (eq. 5);
* ``w_pos``  = ``max(w_pos_min, w_pos_max * r_min / max(r_i, r_min))`` (eq. 6), ``w_theta = w_theta_int``.

The final segment gets ``anchor = goal``, the goal weights and the *goal region*
``r = goal_radius``, ``heading_tol = goal_heading_tol`` (default 0.025 m and 0.5 deg: half the
validator's task tolerance). The paper writes ``T_N = {p_g}``; an exact point makes the last
in-slot correction of a tight parallel park infeasible where a pose 0.01 m and 0.1 deg off the goal
is reachable, the goal weights already pull the end onto ``p_g``, and the paper's own Table I
reports nonzero terminal errors for every OCP method. ``goal_radius = 0`` restores the exact point
(docs/grounding.md). With ``soft_constraints=False`` (the paper's "w/o intermediate soft
constraints" ablation) every intermediate endpoint is treated like the task goal: the goal region
and the goal weights, at the anchor the plan gives (``rho`` is still computed and reported, for
diagnosis only).

The paper fixes the weights (80, 200, 400, 1000, 2000); it leaves ``r_min``, ``eps_task``, ``k``,
``rho_cap`` and ``heading_tol`` open. Our defaults and why are in ``docs/grounding.md``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import Any, Mapping

from parkmind.errors import ConfigError
from parkmind.geometry.cspace import clearance_radius
from parkmind.plan.types import GroundedSegment, ManeuverPlan
from parkmind.scene.pose import Pose, wrap_angle
from parkmind.scene.scene import Scene

GOAL_RADIUS = 0.025  # [m] goal region radius: half the validator's goal_position_tol (0.05 m)
GOAL_HEADING_TOL = math.radians(0.5)  # [rad] goal region heading tolerance: half the validator's 1 deg


@dataclass(frozen=True, slots=True)
class GroundingParams:
    """Constants of Algorithm 1. Construct with keywords; unknown keys raise ``TypeError``."""

    r_min: float = 0.10  # [m] lower bound of r_i (eq. 4); also the reference radius of eq. (6)
    eps_task: float = 0.50  # [m] task-level positional tolerance, upper bound of r_i (eq. 4)
    k: float = 0.5  # [-] scale from clearance radius rho_i to tolerance r_i (eq. 4)
    rho_cap: float = 1.0  # [m] cap of the clearance radius (eq. 3)
    heading_tol: float = 0.15  # [rad] Delta theta_tol of eq. (5), about 8.6 deg
    w_pos_min: float = 80.0  # [-] paper, eq. (6)
    w_pos_max: float = 200.0  # [-] paper, eq. (6)
    w_theta_int: float = 400.0  # [-] paper, heading weight of intermediate anchors
    w_pos_goal: float = 1000.0  # [-] paper, position weight of the final segment
    w_theta_goal: float = 2000.0  # [-] paper, heading weight of the final segment
    goal_radius: float = GOAL_RADIUS  # [m] r of the goal region T_N (0: T_N = {p_g} exactly)
    goal_heading_tol: float = GOAL_HEADING_TOL  # [rad] heading tolerance of T_N
    soft_constraints: bool = True  # False: every endpoint is a task goal (ablation)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "soft_constraints":
                if not isinstance(value, bool):
                    raise ConfigError(f"GroundingParams.soft_constraints must be a bool, got {value!r}")
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"GroundingParams.{f.name} must be a finite number, got {value!r}")
            object.__setattr__(self, f.name, float(value))
        for name in ("r_min", "k", "rho_cap", "w_pos_min", "w_pos_max", "w_theta_int", "w_pos_goal", "w_theta_goal"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"GroundingParams.{name} must be > 0, got {getattr(self, name)}")
        for name in ("heading_tol", "goal_heading_tol"):
            if not 0.0 <= getattr(self, name) < math.pi:
                raise ValueError(f"GroundingParams.{name} must lie in [0, pi), got {getattr(self, name)}")
        if self.goal_radius < 0.0:
            raise ValueError(f"GroundingParams.goal_radius must be >= 0, got {self.goal_radius}")
        if self.eps_task < self.r_min:
            raise ValueError(f"GroundingParams.eps_task ({self.eps_task}) must be >= r_min ({self.r_min})")
        if self.w_pos_min > self.w_pos_max:
            raise ValueError(f"GroundingParams.w_pos_min ({self.w_pos_min}) must be <= w_pos_max ({self.w_pos_max})")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "GroundingParams":
        """Build from a config mapping; unknown keys raise ``TypeError`` listing the allowed ones."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"unknown GroundingParams key(s) {unknown}; allowed: {sorted(known)}")
        return cls(**dict(data))

    def with_(self, **changes: Any) -> "GroundingParams":
        """A copy with some fields changed (unknown keys raise ``TypeError``)."""
        return replace(self, **changes)

    def to_dict(self) -> dict:
        return asdict(self)


def tolerance_radius(rho: float, params: GroundingParams) -> float:
    """``r_i`` of eq. (4) from a clearance radius ``rho`` [m]."""
    return max(params.r_min, min(params.eps_task, params.k * rho))


def position_weight(radius: float, params: GroundingParams) -> float:
    """``w_pos(r_i)`` of eq. (6)."""
    return max(params.w_pos_min, params.w_pos_max * params.r_min / max(radius, params.r_min))


def ground_plan(plan: ManeuverPlan, scene: Scene, params: GroundingParams = GroundingParams()) -> tuple[GroundedSegment, ...]:
    """Algorithm 1: map the plan Pi to the grounded plan Gamma (one entry per segment, in order)."""
    out: list[GroundedSegment] = []
    n = len(plan.segments)
    for i, seg in enumerate(plan.segments):
        if i == n - 1:
            out.append(
                GroundedSegment(
                    index=i, anchor=scene.goal, mode=seg.mode, rationale=seg.rationale, rho=None,
                    radius=params.goal_radius, heading_tol=params.goal_heading_tol, w_pos=params.w_pos_goal,
                    w_theta=params.w_theta_goal, is_final=True,
                )
            )
            continue
        rho = float(clearance_radius(scene, seg.anchor, rho_cap=params.rho_cap))
        if params.soft_constraints:
            radius = tolerance_radius(rho, params)
            grounded = dict(radius=radius, heading_tol=params.heading_tol,
                            w_pos=position_weight(radius, params), w_theta=params.w_theta_int)
        else:
            grounded = dict(radius=params.goal_radius, heading_tol=params.goal_heading_tol,
                            w_pos=params.w_pos_goal, w_theta=params.w_theta_goal)
        out.append(GroundedSegment(index=i, anchor=seg.anchor, mode=seg.mode, rationale=seg.rationale,
                                   rho=rho, is_final=False, **grounded))
    return tuple(out)


def terminal_errors(pose: Pose, seg: GroundedSegment) -> tuple[float, float]:
    """Position distance [m] and absolute wrapped heading difference [rad] from the anchor."""
    return (math.hypot(pose.x - seg.anchor.x, pose.y - seg.anchor.y), abs(wrap_angle(pose.theta - seg.anchor.theta)))


def in_terminal_region(pose: Pose, seg: GroundedSegment, *, pos_slack: float = 0.0, heading_slack: float = 0.0) -> bool:
    """Whether ``pose`` lies in T_i (eq. 5), optionally enlarged by ``pos_slack`` [m] and
    ``heading_slack`` [rad] (numerical tolerance of the caller; the exact set has none)."""
    dpos, dth = terminal_errors(pose, seg)
    return dpos <= seg.radius + pos_slack and dth <= seg.heading_tol + heading_slack


def terminal_region_dict(seg: GroundedSegment, origin: tuple[float, float] = (0.0, 0.0)) -> dict:
    """JSON-ready description of Gamma_i; the anchor is shifted by ``origin`` (local -> world)."""
    return {
        "index": seg.index,
        "anchor": [seg.anchor.x + origin[0], seg.anchor.y + origin[1], seg.anchor.theta],
        "mode": seg.mode,
        "rationale": seg.rationale,
        "rho": seg.rho,
        "radius": seg.radius,
        "heading_tol": seg.heading_tol,
        "w_pos": seg.w_pos,
        "w_theta": seg.w_theta,
        "is_final": seg.is_final,
    }
