"""``ha-ocp``: the dense Hybrid A* trajectory refined by the shared signed-speed OCP (Table I, "HA*+OCP").

Hybrid A* (:mod:`parkmind.search`, at most ``search_share`` of the budget) gives a dynamically
consistent trajectory; its states ``(x, y, theta, v, delta)`` are resampled onto the OCP's knots
uniformly in its own time, and the controls are its controls averaged over each OCP interval
(:func:`parkmind.ocp.signed.knot_guess_from_trajectory`). The OCP then optimises the whole task
with free direction (``v`` may change sign), the goal as exact terminal pose, and the result is
validated per gear (:mod:`parkmind.planning.refine`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from parkmind.planning.hybrid_astar import run_search, search_diagnostics
from parkmind.planning.interface import Budget, Planner, PlannerResult
from parkmind.planning.refine import RefineOptions, refine
from parkmind.scene.scene import Scene
from parkmind.search import HybridAStarOptions

SEARCH_SHARE = 0.5  # [-] fraction of the planning budget the Hybrid A* stage may use


@dataclass(frozen=True)
class HAOCPOptions:
    """Settings of HA* + OCP (``search.time_budget`` is replaced by the planner budget share)."""

    search: HybridAStarOptions = field(default_factory=HybridAStarOptions)
    search_share: float = SEARCH_SHARE
    refine: RefineOptions = field(default_factory=RefineOptions)

    def __post_init__(self) -> None:
        if not 0.0 < self.search_share <= 1.0:
            raise ValueError(f"search_share must lie in (0, 1], got {self.search_share}")


class HAOCPPlanner(Planner):
    """Hybrid A* warm start + one signed-speed OCP over the whole task."""

    name = "ha-ocp"

    def __init__(self, options: HAOCPOptions | None = None):
        self.options = options or HAOCPOptions()

    def describe(self) -> dict:
        return {"name": self.name, "options": asdict(self.options)}

    def _plan(self, scene: Scene, budget: Budget) -> PlannerResult:
        o = self.options
        res = run_search(scene, o.search, min(budget.remaining, o.search_share * budget.seconds))
        timing = {"search": res.time}
        diag = search_diagnostics(res)
        if not res.success:
            return self.failure(res.status, f"Hybrid A*: {res.message}", timing, diagnostics=diag, raw=res)
        return refine(self, scene, res.trajectory, budget, timing, diag, o.refine, label="Hybrid A* trajectory",
                      raw=res)
