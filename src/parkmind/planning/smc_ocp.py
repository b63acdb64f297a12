"""``smc-ocp``: Sparse Maneuver-Corridor OCP, the deterministic non-LLM sparse baseline (Table I).

From the same Hybrid A* route as HA* + OCP, split into gear-consistent segments (the
trajectory's gear labels), :func:`sparse_plan` takes four fixed arc-length anchors per gear
(:data:`ANCHOR_FRACTIONS`: the HA* knots nearest to 1/4, 2/4, 3/4 and the end of the gear's
length), each with the gear's mode; the last anchor of the last gear is the goal. This sparse
:class:`~parkmind.plan.types.ManeuverPlan` goes through the same grounding (Algorithm 1) and
sequential segment OCPs as SE-LLM-OCP (:func:`parkmind.ocp.sequential.solve_plan`) — without the
dense search trajectory or a state warm start: each segment OCP builds its own guesses (Dubins,
Hermite).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from parkmind.ocp.budgeted import budgeted
from parkmind.ocp.sequential import PlanOptions, solve_plan
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.planning.hybrid_astar import run_search, search_diagnostics
from parkmind.planning.interface import Budget, Planner, PlannerResult
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.search import HybridAStarOptions
from parkmind.trajectory import Trajectory

ANCHOR_FRACTIONS = (0.25, 0.5, 0.75, 1.0)  # [-] of each gear segment's arc length
SEARCH_SHARE = 0.5  # [-] fraction of the planning budget the Hybrid A* stage may use


def sparse_plan(scene: Scene, trajectory: Trajectory, fractions=ANCHOR_FRACTIONS) -> ManeuverPlan:
    """Anchors at fixed arc-length fractions of every gear of ``trajectory`` (``segment`` = gear;
    the knot where the label changes is the cusp that ends the earlier gear)."""
    seg = trajectory.segment
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(trajectory.x), np.diff(trajectory.y)))])
    change = np.flatnonzero(np.diff(seg) != 0) + 1
    starts = [0, *change.tolist()]
    ends = [*change.tolist(), len(seg) - 1]
    out: list[PlanSegment] = []
    n = len(starts)
    for i, (a, b) in enumerate(zip(starts, ends)):
        mode = "forward" if float(np.sum(trajectory.v[a : b + 1])) >= 0.0 else "reverse"
        for j, f in enumerate(fractions):
            last = i == n - 1 and j == len(fractions) - 1
            if last:
                anchor = scene.goal
            else:
                target = s[a] + f * (s[b] - s[a])
                k = a + int(np.argmin(np.abs(s[a : b + 1] - target)))
                anchor = Pose(float(trajectory.x[k]), float(trajectory.y[k]), float(trajectory.theta[k]))
            why = f"gear {i + 1}/{n} ({mode}): Hybrid A* anchor at {f:.2f} of its arc length"
            out.append(PlanSegment(anchor, mode, "the goal" if last else why))
    return ManeuverPlan(tuple(out))


@dataclass(frozen=True)
class SMCOCPOptions:
    """Settings of SMC-OCP (``search.time_budget`` is replaced by the planner budget share)."""

    search: HybridAStarOptions = field(default_factory=HybridAStarOptions)
    search_share: float = SEARCH_SHARE
    fractions: tuple[float, ...] = ANCHOR_FRACTIONS
    plan: PlanOptions = field(default_factory=PlanOptions)

    def __post_init__(self) -> None:
        if not 0.0 < self.search_share <= 1.0:
            raise ValueError(f"search_share must lie in (0, 1], got {self.search_share}")
        f = tuple(self.fractions)
        if not f or f[-1] != 1.0 or any(x <= 0.0 for x in f) or any(b <= a for a, b in zip(f, f[1:])):
            raise ValueError(f"fractions must increase in (0, 1] and end with 1.0, got {self.fractions}")


class SMCOCPPlanner(Planner):
    """Hybrid A* route -> fixed sparse anchors -> grounding + sequential segment OCPs."""

    name = "smc-ocp"

    def __init__(self, options: SMCOCPOptions | None = None):
        self.options = options or SMCOCPOptions()

    def describe(self) -> dict:
        o = self.options
        return {"name": self.name, "search": asdict(o.search), "search_share": o.search_share,
                "fractions": list(o.fractions)}

    def _plan(self, scene: Scene, budget: Budget) -> PlannerResult:
        o = self.options
        res = run_search(scene, o.search, min(budget.remaining, o.search_share * budget.seconds))
        timing = {"search": res.time}
        diag = search_diagnostics(res)
        if not res.success:
            return self.failure(res.status, f"Hybrid A*: {res.message}", timing, diagnostics=diag, raw=res)
        plan = sparse_plan(scene, res.trajectory, o.fractions)
        diag["anchors"] = len(plan)
        if budget.exhausted:
            return self.failure("budget_exhausted", f"time budget of {budget.seconds:.3g} s used up before the OCPs",
                                timing, diagnostics=diag, plan=plan, raw=res)
        pr = solve_plan(scene, plan, budgeted(o.plan))
        timing.update({f"ocp_{k}": v for k, v in pr.timing.items()})
        diag.update({"plan_status": pr.status, "failed_segment": pr.failed_segment,
                     "segments_solved": sum(s.success for s in pr.segments), "backtracked": list(pr.backtracked),
                     "joined": list(pr.joined)})
        status, message = pr.status, pr.message
        if not pr.success and pr.status == "segment_failed" and budget.exhausted:
            status, message = "budget_exhausted", f"time budget of {budget.seconds:.3g} s exhausted; {message}"
        return PlannerResult(self.name, pr.success, status, message, pr.trajectory, pr.grounded, pr.validation,
                             pr.metrics, timing, diagnostics=diag, plan=plan, segments=pr.segments,
                             extra={"failed_segment": pr.failed_segment, "backtracked": list(pr.backtracked),
                                    "joined": list(pr.joined)},
                             raw={"search": res, "plan": pr})
