"""One planning request end to end, as ``parkmind plan`` runs it: plan a scene with a planner
(the online loop with a decider for ``se-llm-ocp``, the common :class:`Planner` interface for a
baseline), optionally execute the final trajectory in closed loop, and build the result JSON.

The CLI (``parkmind plan``) and the web server (``parkmind serve``) both call :func:`plan_scene`,
so the same scene and options give the same result JSON either way.

>>> outcome = plan_scene(load_scene("bay-reverse-01"), PlanRequest(simulate=True))  # doctest: +SKIP
>>> outcome.data["success"], outcome.data["simulation"]["status"]                   # doctest: +SKIP
(True, 'reached')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Callable, Mapping

from parkmind.decision.online import MAX_ATTEMPTS, OnlineOptions, OnlineResult, run_online
from parkmind.decision.registry import DEFAULT_DECIDER, make_decider
from parkmind.errors import ConfigError
from parkmind.knowledge.base import KnowledgeBase
from parkmind.ocp.grounding import GroundingParams
from parkmind.ocp.sequential import PlanOptions
from parkmind.planning.interface import DEFAULT_BUDGET, PlannerResult
from parkmind.planning.registry import DEFAULT_PLANNER, PLANNERS, make_planner
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory

Progress = Callable[[dict], None]
LLM_TIMEOUT = 60.0  # [s] default timeout of one LLM request (= OpenAIDecider's)
LLM_RETRIES = 3  # [-] default retries of an LLM server fault (= OpenAIDecider's)

_BOOLS = ("image", "feedback", "soft_constraints", "simulate")
_TEXTS = ("planner", "decider", "base_url", "model", "knowledge", "record", "transcript")


@dataclass(frozen=True)
class PlanRequest:
    """The options of ``parkmind plan`` (same names, same defaults).

    ``budget`` [s] is the wall-clock planning budget; ``decider``, ``base_url``, ``model``,
    ``image``, ``record`` (transcript to write) and ``transcript`` (to replay) choose the decider
    (:func:`parkmind.decision.registry.make_decider`); ``attempts``, ``feedback`` and
    ``soft_constraints`` set the online loop and Algorithm 1; ``knowledge`` is the knowledge base
    (:func:`parkmind.knowledge.store.resolve_knowledge`: ``shipped``, ``empty`` or a file). All of
    these but ``budget`` apply to ``se-llm-ocp`` only. ``simulate`` executes the final trajectory with the Stanley-PID
    controller (``parkmind.control.simulate``) and adds ``"simulation"`` to the result JSON."""

    planner: str = DEFAULT_PLANNER
    budget: float = DEFAULT_BUDGET  # [s]
    decider: str = DEFAULT_DECIDER
    base_url: str | None = None
    model: str | None = None
    image: bool = True
    attempts: int = MAX_ATTEMPTS
    feedback: bool = True
    soft_constraints: bool = True
    knowledge: str = "shipped"
    simulate: bool = False
    record: str | Path | None = None
    transcript: str | Path | None = None
    llm_timeout: float = LLM_TIMEOUT  # [s] per LLM request (openai decider), cut to the time left
    llm_retries: int = LLM_RETRIES  # [-] retries of an LLM server fault, each within the time left

    def __post_init__(self) -> None:
        if self.planner not in PLANNERS:
            raise ConfigError(f"unknown planner {self.planner!r}; choose one of {', '.join(PLANNERS)}")
        budget = self.budget
        if isinstance(budget, bool) or not isinstance(budget, (int, float)) or not (math.isfinite(budget) and budget > 0):
            raise ConfigError(f"planning budget must be a finite number of seconds > 0, got {budget!r}")
        t = self.llm_timeout
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not (math.isfinite(t) and t > 0):
            raise ConfigError(f"llm_timeout must be a finite number of seconds > 0, got {t!r}")
        if isinstance(self.llm_retries, bool) or not isinstance(self.llm_retries, int) or self.llm_retries < 0:
            raise ConfigError(f"llm_retries must be an integer >= 0, got {self.llm_retries!r}")
        if isinstance(self.attempts, bool) or not isinstance(self.attempts, int) or self.attempts < 1:
            raise ConfigError(f"attempts must be an integer >= 1, got {self.attempts!r}")
        for name in _BOOLS:
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"{name} must be true or false, got {getattr(self, name)!r}")
        for name in ("decider", "base_url", "model", "knowledge"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, str):
                raise ConfigError(f"{name} must be a string, got {value!r}")
        if not str(self.knowledge).strip():
            raise ConfigError("knowledge must name a knowledge base: shipped, empty or a .json file")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None) -> "PlanRequest":
        """Build from a JSON object (the web API's ``options``); unknown keys are errors."""
        if data is None:
            return cls()
        if not isinstance(data, Mapping):
            raise ConfigError(f"plan options must be a JSON object, got {type(data).__name__}")
        known = [f.name for f in fields(cls)]
        unknown = sorted(set(data) - set(known))
        if unknown:
            raise ConfigError(f"unknown plan option(s) {unknown}; allowed: {', '.join(known)}")
        for name in _TEXTS:
            if data.get(name) is not None and not isinstance(data[name], str):
                raise ConfigError(f"{name} must be a string, got {data[name]!r}")
        return cls(**{k: v for k, v in data.items() if v is not None})

    def to_dict(self) -> dict:
        return {f.name: (str(v) if isinstance(v, Path) else v) for f in fields(self) for v in [getattr(self, f.name)]}


@dataclass(frozen=True, eq=False)
class PlanOutcome:
    """What :func:`plan_scene` did. ``data`` is the result JSON (world frame) that
    ``parkmind plan --out`` writes; ``trajectory`` / ``grounded`` the final trajectory (validated,
    else the last one solved; None if there is none) and what it was judged against; ``simulation``
    the closed-loop run (None when not requested or nothing to execute); ``online`` the online
    loop's record (``se-llm-ocp``) or ``baseline`` the planner's result (any other planner)."""

    request: PlanRequest
    data: dict
    planned: bool
    trajectory: Trajectory | None
    grounded: tuple
    simulation: Any = None
    online: OnlineResult | None = None
    baseline: PlannerResult | None = None

    @property
    def success(self) -> bool:
        """Planning validated and, if the closed loop was requested, it succeeded too (the exit
        code 0 of ``parkmind plan``)."""
        if not self.planned:
            return False
        return not self.request.simulate or (self.simulation is not None and self.simulation.success)


def plan_scene(scene: Scene, request: PlanRequest = PlanRequest(), knowledge: KnowledgeBase | None = None, *,
               progress: Progress | None = None) -> PlanOutcome:
    """Plan ``scene`` as ``request`` says (see the module docstring); ``knowledge`` (a base
    already loaded) replaces ``request.knowledge``. ``progress`` receives the
    online loop's events (``se-llm-ocp`` only, :mod:`parkmind.decision.online`). Bad options raise
    :class:`~parkmind.errors.ConfigError`, a vehicle the controller cannot drive a
    :class:`~parkmind.errors.ParkmindError` (as ``parkmind plan --simulate`` does); planning
    failures are statuses in the result."""
    if request.planner != "se-llm-ocp":
        result = make_planner(request.planner).plan(scene, budget=request.budget)
        data = result.to_dict(scene)
        outcome = PlanOutcome(request, data, result.success, result.trajectory, tuple(result.grounded), baseline=result)
    else:
        decider = make_decider(request.decider, base_url=request.base_url, model=request.model, image=request.image,
                               record=request.record, transcript=request.transcript,
                               timeout=request.llm_timeout, retries=request.llm_retries)
        options = OnlineOptions(max_attempts=request.attempts, feedback=request.feedback, time_budget=request.budget,
                                plan=PlanOptions(grounding=GroundingParams(soft_constraints=request.soft_constraints)))
        if knowledge is None:
            from parkmind.knowledge.store import resolve_knowledge

            knowledge = resolve_knowledge(request.knowledge)
        online = run_online(scene, decider, options, knowledge, progress=progress)
        final = online.final
        outcome = PlanOutcome(request, online.to_dict(scene), online.success,
                              None if final is None else final.trajectory, () if final is None else final.grounded,
                              online=online)
    if not request.simulate:
        return outcome
    sim = simulate_final(scene, outcome.trajectory, plan_validated=outcome.planned, data=outcome.data)
    return PlanOutcome(request, outcome.data, outcome.planned, outcome.trajectory, outcome.grounded, sim,
                       outcome.online, outcome.baseline)


def simulate_final(scene: Scene, trajectory: Trajectory | None, *, plan_validated: bool, data: dict):
    """Closed-loop run of ``trajectory`` with the default controller and no disturbance; sets
    ``data["simulation"]`` (None when there is nothing to execute) and returns the
    SimulationResult (or None)."""
    if trajectory is None or len(trajectory) < 2:
        data["simulation"] = None
        return None
    from parkmind.control import ControllerParams, Disturbances, simulate
    from parkmind.control.record import simulation_record

    params, disturbances = ControllerParams(), Disturbances()
    sim = simulate(scene, trajectory, params, disturbances, plan_validated=plan_validated)
    data["simulation"] = simulation_record(scene, sim, params, disturbances)
    return sim
