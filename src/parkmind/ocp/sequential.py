"""``solve_plan``: ground a maneuver plan, solve its segment OCPs in sequence, validate the result.

This is the low-level layer of the paper end to end (§III-A.2, §III-A.3), usable on its own:

1. Algorithm 1 grounds the plan into terminal regions and penalties (:mod:`parkmind.ocp.grounding`);
2. segment i starts from segment i-1's *optimized* terminal state, including v and delta (the
   first from the start pose at rest with straight wheels), and is solved by
   :func:`parkmind.ocp.solve_segment`;
3. the assembled trajectory is checked by the independent validator and measured.

**Backtracking** (our addition; the paper solves the segments strictly in sequence): a terminal
region T_i lets segment i end up to r_i and Delta theta_tol off its anchor, and where the next
segment is short that slack can leave it nothing feasible (a 0.7 m correction that must also
remove 8 deg of heading, or a start already on its anchor with only the heading wrong). So when
segment i+1 fails and segment i ended off its anchor (more than ``BACKTRACK_POS`` /
``BACKTRACK_HEADING``), segment i is solved once more with a tight terminal region around the
same anchor (``TIGHT_RADIUS``, ``TIGHT_HEADING``, the goal weights) and segment i+1 is retried
from there. Each segment is tightened at most once; the decider's anchors are never moved. The
tightened region is a subset of T_i, and it is what the result reports and the validator checks.

**Joint re-solve** (our addition too): when segment i+1 still fails, segments i and i+1 are
solved once as one two-phase NLP from segment i's start, the stop between them free in T_i
(:func:`parkmind.ocp.joint.solve_chain`; ``joint_depth`` > 1 goes on with i-1..i+1 and so on);
the chain replaces the results only if each part passes the checks of its own segment. ``joined``
lists the i of each failure that was re-solved so; the joint tries of a failure are in its
diagnostics.

The sequence stops at the first segment that fails (its successors would start from a state the
plan did not intend); the failed segment's best iterate is kept in the partial trajectory and its
diagnostics say why. Non-convergence is a status of :class:`PlanResult`, never an exception.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from parkmind.deadline import current_deadline
from parkmind.kinematics import model_for
from parkmind.ocp.grounding import GroundingParams, ground_plan, terminal_errors, terminal_region_dict
from parkmind.ocp.joint import solve_chain
from parkmind.ocp.result import SegmentResult
from parkmind.ocp.segment import SegmentOptions, solve_segment
from parkmind.ocp.solvers import CasadiSolver, Ipopt
from parkmind.ocp.transcription import MultipleShooting
from parkmind.plan.schema import plan_to_dict
from parkmind.plan.types import GroundedSegment, ManeuverPlan
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.validation import Metrics, ValidationOptions, ValidationReport, compute_metrics, validate

RESULT_FORMAT = "parkmind.result/1"
BACKTRACK_POS = 0.02  # [m] segment i ended this far from its anchor: worth tightening
BACKTRACK_HEADING = 0.02  # [rad] ... or this far off its heading
TIGHT_RADIUS = 0.005  # [m] r of the tightened terminal region
TIGHT_HEADING = 0.005  # [rad] heading tolerance of the tightened terminal region


@dataclass(frozen=True)
class PlanOptions:
    """Everything system-defined about solving a plan (the decider never sets these)."""

    grounding: GroundingParams = field(default_factory=GroundingParams)
    segment: SegmentOptions = field(default_factory=SegmentOptions)
    validation: ValidationOptions = field(default_factory=ValidationOptions)
    transcription: MultipleShooting = field(default_factory=MultipleShooting)
    solver: Ipopt | CasadiSolver = field(default_factory=Ipopt)
    backtrack: bool = True  # re-solve segment i on a tight region when segment i+1 fails (see module doc)
    joint_depth: int = 1  # then solve segments i+1-m..i+1 as one NLP, m = 1..joint_depth (ocp.joint; 0: off)

    def __post_init__(self) -> None:
        if isinstance(self.joint_depth, bool) or not isinstance(self.joint_depth, int) or self.joint_depth < 0:
            raise ValueError(f"PlanOptions.joint_depth must be an integer >= 0, got {self.joint_depth!r}")


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Outcome of :func:`solve_plan`.

    ``status``: ``validated`` (success), ``segment_failed`` (a segment OCP did not solve; see
    ``failed_segment`` and its diagnostics), ``validation_failed`` (all segments solved, the
    validator rejected the assembled trajectory), ``budget_exhausted`` (the planning deadline,
    :mod:`parkmind.deadline`, passed before every segment was solved: ``segments`` holds those
    solved so far, ``trajectory`` their partial concatenation).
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
    backtracked: tuple[int, ...] = ()  # segments re-solved on a tightened terminal region
    joined: tuple[int, ...] = ()  # i: segments i and i + 1 were re-solved jointly (ocp.joint)

    @property
    def message(self) -> str:
        if self.success:
            return f"validated: {len(self.segments)} segment(s), trajectory duration {self.trajectory.duration:.1f} s"
        if self.status == "budget_exhausted":
            return (f"time budget exhausted after {len(self.segments)} of {len(self.grounded)} segment(s); "
                    "give a larger --budget")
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
            "backtracked": list(self.backtracked),
            "joined": list(self.joined),
        }


def initial_state(scene: Scene) -> np.ndarray:
    """``x_init`` of the first segment: the start pose, at rest (the car: wheels straight; every
    state after ``v`` zero)."""
    s = scene.start
    return np.concatenate([[s.x, s.y, s.theta], np.zeros(model_for(scene.vehicle).nx - 3)])


def tightened(seg: GroundedSegment, params: GroundingParams) -> GroundedSegment:
    """``seg`` with a tight terminal region around the same anchor and the goal weights."""
    return replace(seg, radius=min(seg.radius, TIGHT_RADIUS), heading_tol=min(seg.heading_tol, TIGHT_HEADING),
                   w_pos=params.w_pos_goal, w_theta=params.w_theta_goal)


def _off_anchor(res: SegmentResult, seg: GroundedSegment) -> bool:
    dpos, dth = terminal_errors(Pose(*(float(v) for v in res.final_state[:3])), seg)
    return dpos > BACKTRACK_POS or dth > BACKTRACK_HEADING


def solve_grounded(scene: Scene, plan: ManeuverPlan, grounded, options: PlanOptions = PlanOptions(),
                   t_ground: float = 0.0, *, on_segment: Callable[[SegmentResult], None] | None = None) -> PlanResult:
    """Steps 2-3 of :func:`solve_plan` for an already grounded plan (with backtracking).

    ``on_segment`` (optional progress hook) is called with each segment's final result, in order,
    as soon as it is known (after its backtracking and joint re-solves)."""
    t0 = time.perf_counter()
    grounded = list(grounded)
    starts = [initial_state(scene)]
    results: list[SegmentResult] = []
    backtracked: list[int] = []
    joined: list[int] = []
    solver_time = 0.0  # [s] every solver call, superseded ones included

    def solve(x0, g: GroundedSegment) -> SegmentResult:
        nonlocal solver_time
        r = solve_segment(scene, x0, g, options.segment, transcription=options.transcription, solver=options.solver)
        solver_time += r.solve_time
        return r

    def joint(i: int, failed: SegmentResult) -> SegmentResult:
        """Segments i-1, i (then i-2..i, ... up to ``joint_depth``) solved as one NLP; on success the earlier results and
        starts are replaced and segment i's result is returned, else ``failed`` with the joint
        tries appended to its diagnostics."""
        nonlocal solver_time
        records = []
        for m in range(1, min(options.joint_depth, i) + 1):
            if records and current_deadline().expired():
                break
            chain, record = solve_chain(scene, starts[i - m], grounded[i - m : i + 1], results[i - m : i],
                                        options.segment, transcription=options.transcription, solver=options.solver)
            solver_time += record.solve_time
            records.append(record)
            if chain is not None:
                for j, r in zip(range(i - m, i), chain[:-1]):
                    results[j], starts[j + 1] = r, r.final_state
                return chain[-1]
        d = failed.diagnostics
        diag = replace(d, tries=tuple(d.tries) + tuple(records),
                       summary=d.summary + "".join(f"; then {r.reason}: {r.status}" for r in records))
        return replace(failed, diagnostics=diag)

    deadline = current_deadline()
    stopped = False
    i = 0
    while i < len(grounded):
        if results and deadline.expired():
            stopped = True
            break
        res = solve(starts[i], grounded[i])
        if (not res.success and options.backtrack and i > 0 and (i - 1) not in backtracked
                and not deadline.expired() and _off_anchor(results[i - 1], grounded[i - 1])):
            backtracked.append(i - 1)
            tight = tightened(grounded[i - 1], options.grounding)
            prev = solve(starts[i - 1], tight)
            if prev.success:
                retry = solve(prev.final_state, grounded[i])
                if retry.success:  # keep the tightened segment only when it helped
                    grounded[i - 1], results[i - 1], starts[i] = tight, prev, prev.final_state
                    res = retry
        if (not res.success and options.joint_depth > 0 and i > 0 and (i - 1) not in joined
                and not deadline.expired()):
            joined.append(i - 1)
            res = joint(i, res)
        results.append(res)
        if on_segment is not None:
            on_segment(res)
        if not res.success:
            break
        starts.append(res.final_state)
        i += 1
    t_seg = time.perf_counter() - t0
    grounded = tuple(grounded)
    traj = Trajectory.concatenate([r.trajectory for r in results])
    failed = next((r.segment for r in results if not r.success), None)
    timing = {"grounding": t_ground, "segments": t_seg, "solver": solver_time}
    bt = tuple(backtracked)
    if stopped:
        timing["validation"] = 0.0
        timing["total"] = t_ground + t_seg
        return PlanResult(False, "budget_exhausted", plan, grounded, tuple(results), traj, None, None,
                          timing, failed_segment=len(results), backtracked=bt, joined=tuple(joined))
    if failed is not None:
        timing["validation"] = 0.0
        timing["total"] = t_ground + t_seg
        return PlanResult(False, "segment_failed", plan, grounded, tuple(results), traj, None, None,
                          timing, failed_segment=failed, backtracked=bt, joined=tuple(joined))
    t1 = time.perf_counter()
    report = validate(scene, traj, grounded, options.validation)
    metrics = compute_metrics(traj, scene)
    timing["validation"] = time.perf_counter() - t1
    timing["total"] = t_ground + t_seg + timing["validation"]
    status = "validated" if report.ok else "validation_failed"
    return PlanResult(report.ok, status, plan, grounded, tuple(results), traj, report, metrics, timing,
                      backtracked=bt, joined=tuple(joined))


def solve_plan(scene: Scene, plan: ManeuverPlan, options: PlanOptions = PlanOptions(), *,
               on_segment: Callable[[SegmentResult], None] | None = None) -> PlanResult:
    """Ground ``plan`` (Algorithm 1), solve the segment OCPs in sequence, validate and measure;
    ``on_segment``: see :func:`solve_grounded`."""
    t0 = time.perf_counter()
    grounded = ground_plan(plan, scene, options.grounding)
    return solve_grounded(scene, plan, grounded, options, time.perf_counter() - t0, on_segment=on_segment)
