"""``hybrid-astar``: the search-only baseline of Table I (HA*).

Wraps :func:`parkmind.search.plan_hybrid_astar`; the planner budget replaces
``HybridAStarOptions.time_budget``. The trajectory is validated by the common validator against
one grounded segment per gear (:func:`parkmind.search.gear_grounded_segments`). HA* ends exactly
at the goal by construction (analytic Reeds–Shepp expansion; rotate–straight–rotate for the robot), so it has no comparable continuous
terminal error: the metrics report the terminal errors as not applicable (NaN; ``null`` in JSON),
as the paper's Table I does ("---").
"""

from __future__ import annotations

from dataclasses import asdict, replace

from parkmind.planning.interface import Budget, Planner, PlannerResult
from parkmind.scene.scene import Scene
from parkmind.search import HybridAStarOptions, HybridAStarResult, gear_grounded_segments, plan_hybrid_astar

MIN_SEARCH_BUDGET = 1e-3  # [s] HybridAStarOptions needs a positive time budget


def search_diagnostics(res: HybridAStarResult) -> dict:
    """JSON-ready summary of a Hybrid A* run."""
    return {
        "search_status": res.status,
        "search_message": res.message,
        "expansions": res.expansions,
        "path_length": res.path_length if res.success else None,
        "gear_changes": res.gear_changes if res.success else None,
        "transition": res.transition,
    }


def run_search(scene: Scene, options: HybridAStarOptions, seconds: float) -> HybridAStarResult:
    """Hybrid A* with ``seconds`` [s] of wall-clock budget."""
    return plan_hybrid_astar(scene, replace(options, time_budget=max(float(seconds), MIN_SEARCH_BUDGET)))


class HybridAStarPlanner(Planner):
    """Hybrid A* with Reeds–Shepp shots, time-parametrised (``search`` options as in
    :class:`~parkmind.search.HybridAStarOptions`)."""

    name = "hybrid-astar"
    platforms = ("bicycle", "diffdrive")  # diffdrive: in-place rotation primitives (parkmind.search.in_place)

    def __init__(self, options: HybridAStarOptions | None = None):
        self.options = options or HybridAStarOptions()

    def describe(self) -> dict:
        return {"name": self.name, "search": asdict(self.options)}

    def _plan(self, scene: Scene, budget: Budget) -> PlannerResult:
        res = run_search(scene, self.options, budget.remaining)
        timing = {"search": res.search_time, "trajectory": res.time - res.search_time}
        diag = search_diagnostics(res)
        if not res.success:
            return self.failure(res.status, f"Hybrid A*: {res.message}", timing, diagnostics=diag, raw=res)
        grounded = gear_grounded_segments(scene, res.trajectory)
        msg = f"validated: Hybrid A* path {res.path_length:.1f} m, {res.gear_changes} gear change(s)"
        return self.judged(scene, res.trajectory, grounded, timing, terminal_errors=False, diagnostics=diag,
                           raw=res, message=msg)
