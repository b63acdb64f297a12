"""``solve_plan``: ground a maneuver plan, solve its segment OCPs in sequence, validate the result.

This is the low-level layer of the paper end to end (§III-A.2, §III-A.3), usable on its own:

1. Algorithm 1 grounds the plan into terminal regions and penalties (:mod:`parkmind.ocp.grounding`);
2. segment i starts from segment i-1's *optimized* terminal state, including v and delta (the
   first from the start pose at rest with straight wheels), and is solved by
   :func:`parkmind.ocp.solve_segment`;
3. the assembled trajectory is checked by the independent validator and measured.

The sequence stops at the first segment that fails (its successors would start from a state the
plan did not intend); the failed segment's best iterate is kept in the partial trajectory and its
diagnostics say why. Non-convergence is a status of :class:`PlanResult`, never an exception.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from parkmind.ocp.grounding import GroundingParams, ground_plan, terminal_region_dict
from parkmind.ocp.result import SegmentResult
from parkmind.ocp.segment import SegmentOptions, solve_segment
from parkmind.ocp.solvers import CasadiSolver, Ipopt
from parkmind.ocp.transcription import MultipleShooting
from parkmind.plan.schema import plan_to_dict
from parkmind.plan.types import GroundedSegment, ManeuverPlan
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.validation import Metrics, ValidationOptions, ValidationReport, compute_metrics, validate

RESULT_FORMAT = "parkmind.result/1"


@dataclass(frozen=True)
class PlanOptions:
    """Everything system-defined about solving a plan (the decider never sets these)."""

    grounding: GroundingParams = field(default_factory=GroundingParams)
    segment: SegmentOptions = field(default_factory=SegmentOptions)
    validation: ValidationOptions = field(default_factory=ValidationOptions)
    transcription: MultipleShooting = field(default_factory=MultipleShooting)
    solver: Ipopt | CasadiSolver = field(default_factory=Ipopt)


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Outcome of :func:`solve_plan`.

    ``status``: ``validated`` (success), ``segment_failed`` (a segment OCP did not solve; see
    ``failed_segment`` and its diagnostics), ``validation_failed`` (all segments solved, the
    validator rejected the assembled trajectory).
    """

    success: bool
    status: str
    plan: ManeuverPlan
    grounded: tuple[GroundedSegment, ...]
    segments: tuple[SegmentResult, ...]  # solved in order; stops at the first failure
    trajectory: Trajectory | None  # assembled (partial when a segment failed)
    validation: ValidationReport | None  # None when a segment failed
    metrics: Metrics | None
    timing: dict[str, float]  # [s] grounding, segments, validation, total
    failed_segment: int | None = None

    @property
    def message(self) -> str:
        if self.success:
            return f"validated: {len(self.segments)} segment(s), {self.trajectory.duration:.1f} s"
        if self.status == "segment_failed":
            seg = self.segments[-1]
            return f"segment {self.failed_segment} failed ({seg.status}): {seg.diagnostics.summary}"
        return self.validation.summary() if self.validation else self.status

    def to_dict(self, scene: Scene) -> dict:
        """The result JSON (world frame): success, plan, trajectory, validation, metrics, timing,
        segments, plus the grounded terminal regions."""
        origin = scene.origin
        return {
            "format": RESULT_FORMAT,
            "scene": scene.name,
            "success": self.success,
            "status": self.status,
            "message": self.message,
            "failed_segment": self.failed_segment,
            "plan": plan_to_dict(self.plan, scene),
            "grounding": [terminal_region_dict(g, origin) for g in self.grounded],
            "trajectory": None if self.trajectory is None else self.trajectory.to_dict(origin),
            "validation": None if self.validation is None else self.validation.to_dict(origin),
            "metrics": None if self.metrics is None else self.metrics.to_dict(),
            "timing": dict(self.timing),
            "segments": [s.to_dict(origin) for s in self.segments],
        }


def initial_state(scene: Scene) -> np.ndarray:
    """``x_init`` of the first segment: the start pose, at rest, wheels straight."""
    s = scene.start
    return np.array([s.x, s.y, s.theta, 0.0, 0.0])


def solve_grounded(scene: Scene, plan: ManeuverPlan, grounded, options: PlanOptions = PlanOptions(),
                   t_ground: float = 0.0) -> PlanResult:
    """Steps 2-3 of :func:`solve_plan` for an already grounded plan."""
    t0 = time.perf_counter()
    x = initial_state(scene)
    results: list[SegmentResult] = []
    for seg in grounded:
        res = solve_segment(scene, x, seg, options.segment, transcription=options.transcription, solver=options.solver)
        results.append(res)
        if not res.success:
            break
        x = res.final_state
    t_seg = time.perf_counter() - t0
    traj = Trajectory.concatenate([r.trajectory for r in results])
    failed = next((r.segment for r in results if not r.success), None)
    timing = {"grounding": t_ground, "segments": t_seg, "solver": float(sum(r.solve_time for r in results))}
    if failed is not None:
        timing["validation"] = 0.0
        timing["total"] = t_ground + t_seg
        return PlanResult(False, "segment_failed", plan, tuple(grounded), tuple(results), traj, None, None,
                          timing, failed_segment=failed)
    t1 = time.perf_counter()
    report = validate(scene, traj, grounded, options.validation)
    metrics = compute_metrics(traj, scene)
    timing["validation"] = time.perf_counter() - t1
    timing["total"] = t_ground + t_seg + timing["validation"]
    status = "validated" if report.ok else "validation_failed"
    return PlanResult(report.ok, status, plan, tuple(grounded), tuple(results), traj, report, metrics, timing)


def solve_plan(scene: Scene, plan: ManeuverPlan, options: PlanOptions = PlanOptions()) -> PlanResult:
    """Ground ``plan`` (Algorithm 1), solve the segment OCPs in sequence, validate and measure."""
    t0 = time.perf_counter()
    grounded = ground_plan(plan, scene, options.grounding)
    return solve_grounded(scene, plan, grounded, options, time.perf_counter() - t0)
