"""One planner interface for SE-LLM-OCP and the Table I baselines.

>>> from parkmind.planning import make_planner, PLANNERS
>>> result = make_planner("ha-ocp").plan(scene, budget=60.0)       # doctest: +SKIP
>>> result.success, result.status, result.metrics, result.to_dict(scene)   # doctest: +SKIP

Planners (:data:`PLANNERS`): ``se-llm-ocp`` (the paper's method, default), ``hybrid-astar``,
``direct-ocp`` (2-D A* + signed-speed OCP), ``ha-ocp`` (Hybrid A* + signed-speed OCP),
``smc-ocp`` (Hybrid A* anchors + sequential segment OCPs). See docs/planners.md.
"""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.planning.interface": ("DEFAULT_BUDGET", "STATUSES", "Budget", "Planner", "PlannerResult"),
    "parkmind.planning.registry": ("DEFAULT_PLANNER", "PLANNERS", "make_planner"),
})

__all__ = [
    "DEFAULT_BUDGET",
    "DEFAULT_PLANNER",
    "PLANNERS",
    "STATUSES",
    "Budget",
    "Planner",
    "PlannerResult",
    "make_planner",
]
