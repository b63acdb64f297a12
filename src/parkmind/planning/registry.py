"""Planners by name: ``make_planner(name, **kwargs)``.

========================  ===============================================================
``se-llm-ocp`` (default)  the paper's method; kwargs ``decider``, ``options`` (OnlineOptions), ``knowledge``
``hybrid-astar``          search only; kwarg ``options`` (HybridAStarOptions)
``direct-ocp``            2-D A* + signed-speed OCP; kwarg ``options`` (DirectOCPOptions)
``ha-ocp``                Hybrid A* + signed-speed OCP; kwarg ``options`` (HAOCPOptions)
``smc-ocp``               Hybrid A* anchors + sequential segment OCPs; kwarg ``options`` (SMCOCPOptions)
========================  ===============================================================
"""

from __future__ import annotations

import inspect

from parkmind.errors import ConfigError
from parkmind.planning.direct_ocp import DirectOCPPlanner
from parkmind.planning.ha_ocp import HAOCPPlanner
from parkmind.planning.hybrid_astar import HybridAStarPlanner
from parkmind.planning.interface import Planner
from parkmind.planning.se_llm_ocp import SELLMOCPPlanner
from parkmind.planning.smc_ocp import SMCOCPPlanner

_CLASSES: dict[str, type[Planner]] = {
    "se-llm-ocp": SELLMOCPPlanner,
    "hybrid-astar": HybridAStarPlanner,
    "direct-ocp": DirectOCPPlanner,
    "ha-ocp": HAOCPPlanner,
    "smc-ocp": SMCOCPPlanner,
}
PLANNERS: tuple[str, ...] = tuple(_CLASSES)
DEFAULT_PLANNER = "se-llm-ocp"


def planner_platforms(name: str) -> tuple[str, ...]:
    """The kinematic models (``vehicle.kinematics``) planner ``name`` supports (``Planner.platforms``)."""
    cls = _CLASSES.get(name)
    if cls is None:
        raise ConfigError(f"unknown planner {name!r}; choose one of {', '.join(PLANNERS)}")
    return tuple(cls.platforms)


def make_planner(name: str = DEFAULT_PLANNER, **kwargs) -> Planner:
    """Build the planner ``name`` (one of :data:`PLANNERS`) with its keyword arguments."""
    cls = _CLASSES.get(name)
    if cls is None:
        raise ConfigError(f"unknown planner {name!r}; choose one of {', '.join(PLANNERS)}")
    allowed = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise ConfigError(f"planner {name!r} takes no argument(s) {unknown}; allowed: {allowed}")
    return cls(**kwargs)
