"""Options of the geometric decider (frozen; unknown keys are a :class:`~parkmind.errors.ConfigError`).

Every constant carries its unit. Lengths of the cost are "metres of driving": a gear change
costs as much as ``gear_change_cost`` metres of path. The defaults are tuned on the built-in
suite and the TPCAP cases (``benchmarks/geometric_decider.py``); see ``docs/decision-geometric.md``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any, Mapping

from parkmind.errors import ConfigError
from parkmind.plan.schema import MAX_SEGMENTS, MAX_SEGMENTS_EXTENDED

TREE_RANKS = ("both", "reeds_shepp", "dubins")


@dataclass(frozen=True)
class GeometricOptions:
    """Constants of the geometric decider. Construct with keywords or :meth:`from_mapping`."""

    # -- single-gear reachability (the OCP's own Dubins initial guess, checked with a margin)
    edge_margin: float = 0.06  # [m] footprint clearance required along a connecting Dubins path (OCP: 0.05)
    overlap_margin: float = 0.0  # [m] margin at which the overlap of a guess that misses edge_margin is measured
    sample_spacing: float = 0.25  # [m] arc length between checked footprints (the OCP scores its guess at 0.25 m)
    radius_factors: tuple[float, ...] = (1.0, 1.3, 1.8)  # Dubins radii, x R_min (as the segment OCP)
    hermite: bool = False  # also count on the OCP's cubic Hermite guess (measured worse: see docs)
    max_edge_length: float = 25.0  # [m] longer single-gear connections are not considered
    # -- staging-pose candidates
    anchor_margin: float = 0.15  # [m] footprint clearance of an intermediate anchor, at least
    rollout_step: float = 0.20  # [m] sampling of the rollouts out of the goal and the start
    rollout_max_length: float = 20.0  # [m] longest rollout
    rollout_max_turn: float = math.radians(180.0)  # [rad] largest heading change of one rollout
    rollout_straights: tuple[float, ...] = (0.0, 0.75, 1.5, 2.5, 4.0, 5.5, 7.0)  # [m] straight before the arc
    rollout_curvatures: tuple[float, ...] = (1.0, 0.6)  # [x kappa_max], both turning directions
    rollout_keep_every: float = math.radians(15.0)  # [rad] heading change between kept rollout poses
    swing_depth: int = 5  # levels of the goal-side (unparking) tree: rollouts + back-and-forth
    swing_margin: float = 0.05  # [m] footprint clearance kept by back-and-forth moves (confined goals)
    tight_stop: float = 0.10  # [m] "drive until blocked" also stops this close before the blocking point (0: off)
    swing_step: float = 0.08  # [m] sampling of back-and-forth moves
    swing_beam: int = 10  # nodes expanded per level of the back-and-forth trees
    start_depth: int = 4  # levels of the start-side tree (rollouts + back-and-forth)
    tree_rank: str = "dubins"  # beam ranking towards the other end: "dubins" (single gear), "reeds_shepp" or "both"
    open_spacing: float = 1.5  # [m] grid of open-area (reorientation) positions
    open_headings: int = 12  # [-] headings per open-area position
    open_max: int = 120  # [-] open-area poses kept (best clearance first, spread out)
    bridge_pairs: int = 400  # [-] shortest start-side x goal-side pairs tried for a Reeds-Shepp bridge
    maneuver_budget: int = 300  # [-] expansions of each multi-point-turn search (0: off), see maneuver.py
    maneuver_chains: int = 12  # [-] joined chains of stops kept per multi-point-turn search
    maneuver_extend: int = 800  # [-] ... expansions while no stop has joined yet (the hard scenes)
    maneuver_goal_extend: int = 3000  # [-] ... of the search out of the goal (a turn-around before a bay)
    maneuver_escalate_always: bool = False  # extend the goal search for every scene, not only when needed
    maneuver_target_cell: float = 0.5  # [m] the goal tree's stops, one per cell of this size (and 24 deg per
    # metre of it), are the start search's targets (0: every stop), see maneuver.py
    pocket_depth: int = 6  # [-] shuffle moves out of a confined goal pocket, at most (0: off), see pocket.py
    pocket_tight: float = 0.02  # [m] a shuffle move stops this close before its blocking point
    pocket_exit: float = 0.50  # [m] footprint clearance that counts as out of the pocket
    pocket_chains: int = 12  # [-] shuffle chains (to the first exits) kept as candidates
    max_goal_side: int = 220  # [-] goal-side candidates kept (rollouts first, then the back-and-forth levels)
    max_start_side: int = 160  # [-] start-side candidates kept
    # -- search and ranking
    max_segments: int = MAX_SEGMENTS  # [-] longest plan proposed (knowledge may raise it to MAX_SEGMENTS_EXTENDED)
    segment_cost: float = 3.0  # [m] per segment (each stop costs time)
    gear_change_cost: float = 4.0  # [m] per gear change
    anchor_clearance_good: float = 1.0  # [m] anchor footprint clearance that earns no penalty (rho_cap)
    anchor_clearance_cost: float = 4.0  # [m] penalty of an anchor with no clearance (linear below the good value)
    edge_clearance_good: float = 0.35  # [m] path clearance that earns no penalty
    edge_clearance_cost: float = 3.0  # [m] penalty of a path at the margin (linear below the good value)
    goal_turn_cost: float = 2.0  # [m per rad] heading change inside the final segment, times confinement
    overlap_cost: float = 40.0  # [m per m] penalty per metre of guess path whose footprint overlaps
    tight_cost: float = 6.0  # [m] penalty of a guess that misses edge_margin (on top of the overlap)
    heuristic_weight: float = 2.0  # [-] weighted A*: f = g + w h (w > 1 trades optimality for speed)
    max_expansions: int = 6000  # [-] search states expanded per plan, at most
    max_evaluations: int = 30000  # [-] connections estimated per search, at most (deterministic budget)
    max_exact: int = 1500  # [-] exact single-gear tests per search, at most (the rest is trusted to the estimate)
    max_restarts: int = 40  # [-] lazy A* passes per search (each re-prices the connections found worse)
    exact_below: float = 0.15  # [m] connections estimated closer than this get the exact test at once
    time_budget: float = 30.0  # [s] wall-time safety cap of one search (the count budgets bind first)
    fragile_cost: float = 8.0  # [m] a connection whose guess turns into a loop from some starts in the terminal region
    # -- the grounding the OCP will apply (Algorithm 1 defaults), for the robustness of connections
    terminal_r_min: float = 0.10  # [m] r_min
    terminal_eps: float = 0.50  # [m] eps_task
    terminal_k: float = 0.5  # [-] k
    terminal_heading_tol: float = 0.15  # [rad] heading tolerance of intermediate terminal regions
    # -- revision
    hotspot_extra: float = 0.15  # [m] room beyond the reported shortfall around a collision
    hotspot_max: float = 0.60  # [m] largest required distance from a collision hot spot
    hotspot_cost: float = 60.0  # [m per m] penalty per metre a guess intrudes into a hot spot's distance
    hotspot_reach: float = 3.0  # [m] a hot spot only constrains footprints within this distance
    mode_switch_cost: float = 6.0  # [m] penalty of keeping the final gear whose entry failed
    similar_position: float = 0.6  # [m] anchors closer than this count as the same anchor
    similar_heading: float = math.radians(12.0)  # [rad] ... and headings closer than this
    shift_steps: tuple[float, ...] = (1.0, 2.0)  # [x (shortfall + hotspot_extra)] anchor shifts tried
    sdf_resolution: float = 0.10  # [m] grid of the free-space distance field

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type in ("bool", bool):
                if not isinstance(value, bool):
                    raise ConfigError(f"GeometricOptions.{f.name} must be true or false, got {value!r}")
                continue
            if f.type in ("str", str):
                if value not in TREE_RANKS:
                    raise ConfigError(f"GeometricOptions.{f.name} must be one of {TREE_RANKS}, got {value!r}")
                continue
            if isinstance(value, tuple):
                if not value or not all(_is_number(v) and v >= 0.0 for v in value):
                    raise ConfigError(f"GeometricOptions.{f.name} must be a non-empty tuple of numbers >= 0, got {value!r}")
                object.__setattr__(self, f.name, tuple(float(v) for v in value))
                continue
            if not _is_number(value) or value < 0.0:
                raise ConfigError(f"GeometricOptions.{f.name} must be a finite number >= 0, got {value!r}")
            if f.type in ("int", int):
                if int(value) != value:
                    raise ConfigError(f"GeometricOptions.{f.name} must be an integer, got {value!r}")
                object.__setattr__(self, f.name, int(value))
            else:
                object.__setattr__(self, f.name, float(value))
        for name in ("sample_spacing", "rollout_step", "swing_step", "open_spacing", "sdf_resolution", "max_edge_length"):
            if getattr(self, name) <= 0.0:
                raise ConfigError(f"GeometricOptions.{name} must be > 0, got {getattr(self, name)}")
        if not 1 <= self.max_segments <= MAX_SEGMENTS_EXTENDED:
            raise ConfigError(f"GeometricOptions.max_segments must lie in 1..{MAX_SEGMENTS_EXTENDED} (the plan "
                              f"schema's MAX_SEGMENTS_EXTENDED), got {self.max_segments}")
        if min(self.radius_factors) < 1.0:
            raise ConfigError(f"GeometricOptions.radius_factors must be >= 1 (x R_min), got {self.radius_factors}")
        if self.overlap_margin > self.edge_margin:
            raise ConfigError("GeometricOptions.overlap_margin must not exceed edge_margin")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None) -> "GeometricOptions":
        """Build from a config mapping; unknown keys raise :class:`ConfigError` listing the allowed ones."""
        data = dict(data or {})
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"unknown GeometricOptions key(s) {unknown}; allowed: {sorted(known)}")
        for key, value in list(data.items()):
            if isinstance(value, list):
                data[key] = tuple(value)
        return cls(**data)

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
