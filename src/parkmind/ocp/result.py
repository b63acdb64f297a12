"""Result of one segment OCP: plain numpy and frozen dataclasses, no CasADi types.

``status`` values (:data:`STATUSES`):

- ``"solved"``: every check passed (solver converged or stopped acceptably, knots clear by
  ``d_safe``, sub-sampled sweep collision-free, terminal region reached, dynamics and bounds met);
- ``"collision"``: an obstacle or the workspace boundary is closer than required (obstacle slack
  in use, or the sub-sampled sweep overlaps);
- ``"terminal_region_missed"``: the end pose is outside ``T_i`` (or not stopped);
- ``"max_iter"``: the solver hit its iteration limit and the iterate fails a check;
- ``"solver_failed"``: the solver stopped otherwise (e.g. infeasible, restoration failed) and
  the iterate fails a check.

``solver_status == "not_solved"`` (with ``status == "collision"``, no tries) means the terminal
region was proved blocked before solving; the trajectory is then the initial guess.

Poses in diagnostics are in the scene's local frame; ``to_dict(origin)`` shifts them to world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from parkmind.trajectory import Trajectory

STATUSES = ("solved", "collision", "terminal_region_missed", "max_iter", "solver_failed")
VIOLATION_KINDS = ("obstacle", "boundary", "terminal_position", "terminal_heading", "terminal_speed", "dynamics", "bounds")


def finite_or_none(value):
    """``value`` as a float, or None when it is None or not finite (strict JSON)."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


@dataclass(frozen=True)
class Violation:
    """One violated constraint of the solved (or last) iterate.

    ``amount`` > 0 is by how much it is violated, in ``unit``: for ``obstacle``/``boundary`` the
    required clearance minus the actual one [m] (``clearance`` < 0 is an overlap); for terminal
    kinds the distance outside ``T_i`` [m] or [rad]; for ``dynamics`` the largest defect; for
    ``bounds`` the excess over the limit named in ``detail``.
    """

    kind: str
    amount: float
    unit: str
    step: int | None = None  # knot index (sub-sampled sweep: the knot that starts the interval)
    time: float | None = None  # [s] from the segment start
    pose: tuple[float, float, float] | None = None  # (x, y, theta) local frame
    obstacle: int | None = None  # index into scene.obstacles
    edge: int | None = None  # workspace boundary edge (vertex i -> i + 1)
    clearance: float | None = None  # [m] actual signed clearance, obstacle/boundary kinds
    detail: str = ""

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        pose = None if self.pose is None else [self.pose[0] + origin[0], self.pose[1] + origin[1], self.pose[2]]
        return {
            "kind": self.kind,
            "amount": finite_or_none(self.amount),
            "unit": self.unit,
            "step": self.step,
            "time": finite_or_none(self.time),
            "pose": pose,
            "obstacle": self.obstacle,
            "edge": self.edge,
            "clearance": finite_or_none(self.clearance),
            "detail": self.detail,
        }


@dataclass(frozen=True)
class TryRecord:
    """One solver attempt of the bounded retry schedule."""

    guess_radius: float  # [m] Dubins turning radius of the initial guess (0: Hermite guess)
    guess_length: float  # [m] path length of the initial guess
    guess_collision: float  # [m^2] footprint overlap of the guess
    N: int  # intervals
    pieces: int  # convex environment pieces in the NLP (before padding)
    status: str
    solver_status: str
    iterations: int
    solve_time: float  # [s] solver call only
    build_time: float  # [s] NLP construction (0 when cached)
    cost: float
    reason: str = ""  # why this try was scheduled

    def to_dict(self) -> dict:
        return {k: (finite_or_none(v) if isinstance(v, float) else v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class SegmentDiagnostics:
    """Evidence for a feedback LLM about one segment OCP."""

    worst: Violation | None  # the most important violated constraint (collisions first)
    violations: tuple[Violation, ...]
    terminal_reached: bool
    terminal_position_error: float  # [m] |p_T - p_i|
    terminal_heading_error: float  # [rad] |wrap(theta_T - theta_i)|
    terminal_radius: float  # [m] r_i (the goal region radius for the final segment)
    terminal_heading_tol: float  # [rad]
    min_clearance: float  # [m] signed, over knots and the sub-sampled sweep
    min_clearance_step: int
    min_clearance_against: str  # e.g. "obstacles[2]" or "workspace boundary edge 3"
    max_slack: float  # [m] largest obstacle slack of the solution
    anchor_violations: tuple[str, ...]  # why the nominal anchor itself is not in C_free, if so
    tries: tuple[TryRecord, ...] = ()
    summary: str = ""

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        return {
            "worst": None if self.worst is None else self.worst.to_dict(origin),
            "violations": [v.to_dict(origin) for v in self.violations],
            "terminal_reached": self.terminal_reached,
            "terminal_position_error": finite_or_none(self.terminal_position_error),
            "terminal_heading_error": finite_or_none(self.terminal_heading_error),
            "terminal_radius": finite_or_none(self.terminal_radius),
            "terminal_heading_tol": finite_or_none(self.terminal_heading_tol),
            "min_clearance": finite_or_none(self.min_clearance),
            "min_clearance_step": self.min_clearance_step,
            "min_clearance_against": self.min_clearance_against,
            "max_slack": finite_or_none(self.max_slack),
            "anchor_violations": list(self.anchor_violations),
            "tries": [t.to_dict() for t in self.tries],
            "summary": self.summary,
        }


@dataclass(frozen=True, eq=False)
class SegmentResult:
    """Outcome of :func:`parkmind.ocp.solve_segment` (non-convergence is a status, not an exception)."""

    success: bool
    status: str
    solver_status: str  # the back end's own return status, e.g. IPOPT's "Solve_Succeeded"
    iterations: int
    solve_time: float  # [s] summed solver time over all tries
    cost: float
    trajectory: Trajectory  # knots of the returned try, segment = the segment index
    diagnostics: SegmentDiagnostics
    segment: int = 0

    @property
    def final_state(self) -> np.ndarray:
        """The model's state (the car: ``[x, y, theta, v, delta]``) at the last knot: the next
        segment's ``x_init``."""
        return self.trajectory.states[-1].copy()

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        """JSON-ready dict (world coordinates with ``origin``)."""
        return {
            "segment": self.segment,
            "success": self.success,
            "status": self.status,
            "solver_status": self.solver_status,
            "iterations": self.iterations,
            "solve_time": finite_or_none(self.solve_time),
            "cost": finite_or_none(self.cost),
            "trajectory": self.trajectory.to_dict(origin),
            "diagnostics": self.diagnostics.to_dict(origin),
        }
