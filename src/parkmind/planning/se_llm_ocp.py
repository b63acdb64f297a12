"""``se-llm-ocp``: the paper's method behind the common planner interface.

Wraps :func:`parkmind.decision.online.run_online` (decide -> ground -> sequential OCPs ->
validate -> feedback, at most ``max_attempts`` attempts) with a decider (default: the embedded
``geometric`` one). The planner budget becomes the online loop's ``time_budget`` (no new attempt
after it), the deadline of every IPOPT call (the plan options' IPOPT is made deadline-aware) and
the decider's own cap (``Decider.for_budget``: the geometric decider's search time). The result JSON is the one of
``parkmind plan`` (:meth:`parkmind.decision.online.OnlineResult.to_dict`) plus ``diagnostics``.
"""

from __future__ import annotations

from dataclasses import replace

from parkmind.decision.base import Decider
from parkmind.decision.online import OnlineOptions, OnlineResult, run_online
from parkmind.decision.registry import DEFAULT_DECIDER, make_decider
from parkmind.errors import ConfigError
from parkmind.knowledge.base import EMPTY, KnowledgeBase
from parkmind.ocp.budgeted import budgeted
from parkmind.planning.interface import Budget, Planner, PlannerResult
from parkmind.scene.scene import Scene


class SELLMOCPPlanner(Planner):
    """SE-LLM-OCP with ``decider`` (a :class:`~parkmind.decision.base.Decider`, or a name for
    :func:`~parkmind.decision.registry.make_decider`: a built-in name or ``"module:Class"``;
    ``None``: the geometric decider), ``options`` (:class:`~parkmind.decision.online.OnlineOptions`)
    and ``knowledge``. Every call plans with ``decider.for_budget(budget)`` (the geometric decider
    caps its search time by the budget)."""

    name = "se-llm-ocp"
    platforms = ("bicycle", "diffdrive")  # the segment OCP has initial guesses for both (ocp.guesses)

    def __init__(self, decider: Decider | str | None = None, options: OnlineOptions | None = None,
                 knowledge: KnowledgeBase = EMPTY):
        if decider is None:
            decider = DEFAULT_DECIDER
        if isinstance(decider, str):
            decider = make_decider(decider)
        elif not isinstance(decider, Decider):
            raise ConfigError(f"decider must be a Decider or a decider name, got {type(decider).__name__}")
        self.decider: Decider = decider
        self.options = options or OnlineOptions()
        self.knowledge = knowledge

    def describe(self) -> dict:
        return {"name": self.name, "decider": self.decider.describe(),
                "max_attempts": self.options.max_attempts, "feedback": self.options.feedback,
                "knowledge_version": self.knowledge.version}

    def _plan(self, scene: Scene, budget: Budget) -> PlannerResult:
        decider = self.decider.for_budget(budget.seconds)
        limit = budget.seconds if self.options.time_budget is None else min(budget.seconds, self.options.time_budget)
        options = replace(self.options, time_budget=limit, plan=budgeted(self.options.plan))
        online = run_online(scene, decider, options, self.knowledge)
        return result_from_online(self.name, scene, online, budget)


def result_from_online(name: str, scene: Scene, online: OnlineResult, budget: Budget) -> PlannerResult:
    """The :class:`PlannerResult` of an online run (keys of ``OnlineResult.to_dict``)."""
    final = online.final
    status = "validated" if online.success else online.status
    if not online.success and (online.status == "budget_exhausted" or budget.exhausted):
        status = "budget_exhausted"
    if final is not None:
        message = final.message
    else:
        message = online.attempts[-1].proposal.error if online.attempts else "no attempt was made"
    if status == "budget_exhausted":
        message = f"time budget of {budget.seconds:.3g} s exhausted after {len(online.attempts)} attempt(s); {message}"
    diag = {
        "online_status": online.status,
        "attempts": len(online.attempts),
        "attempt_status": [a.to_dict(scene)["status"] for a in online.attempts],
        "decider": online.decider.get("name"),
    }
    return PlannerResult(
        name, online.success, status, message or status,
        None if final is None else final.trajectory,
        () if final is None else final.grounded,
        None if final is None else final.validation,
        None if final is None else final.metrics,
        dict(online.timing), diagnostics=diag,
        attempts=tuple(a.to_dict(scene) for a in online.attempts),
        plan=None if final is None else final.plan,
        segments=() if final is None else final.segments,
        decider=online.decider,
        extra={"failed_segment": None if final is None else final.failed_segment,
               "backtracked": [] if final is None else list(final.backtracked),
               "joined": [] if final is None else list(final.joined),
               "knowledge_version": online.knowledge_version,
               "knowledge_retrieved": [r.to_dict() for r in online.retrieved]},
        raw=online,
    )
