"""The single planner interface shared by SE-LLM-OCP and the Table I baselines.

In the style of commonroad-io's planner interface: a :class:`Planner` has a ``name`` and one
method, ``plan(scene, *, budget=60.0) -> PlannerResult``. Every planner

* honours a wall-clock ``budget`` [s] (running out of it is the status ``"budget_exhausted"``,
  never a hang: the budget is the active :class:`parkmind.deadline.Deadline` of the run, which
  the search, every IPOPT call, the decider, the LLM client and the online loop honour);
* never raises on a planning failure (a :class:`~parkmind.errors.ParkmindError` raised inside
  becomes the status ``"error"`` with its message);
* is judged by the common validator: ``success`` means the returned trajectory passed
  :func:`parkmind.validation.validate` against ``grounded`` (the planner's own grounded plan, or
  one segment per gear for planners without a plan).

``PlannerResult.to_dict(scene)`` gives the result JSON of ``parkmind plan`` (world frame).

Statuses (:data:`STATUSES`): ``validated`` (success); ``budget_exhausted``; ``no_path`` (the
search found nothing); ``ocp_failed`` (the signed-speed OCP did not solve); ``segment_failed``
(a segment OCP of a sparse plan did not solve); ``validation_failed`` (a trajectory was produced
but the validator rejected it); ``attempts_exhausted`` (SE-LLM-OCP used all attempts);
``unsupported_vehicle``, ``start_in_collision``, ``goal_in_collision`` (from Hybrid A*);
``error`` (a domain error, e.g. an unusable solver back end).
"""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field, replace
from typing import Any

from parkmind.deadline import Deadline, deadline_scope
from parkmind.errors import BudgetExhausted, ConfigError, ParkmindError, UnsupportedPlatformError
from parkmind.ocp.grounding import terminal_region_dict
from parkmind.ocp.sequential import RESULT_FORMAT
from parkmind.plan.schema import plan_to_dict
from parkmind.plan.types import GroundedSegment, ManeuverPlan
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.validation import Metrics, ValidationOptions, ValidationReport, compute_metrics, validate

DEFAULT_BUDGET = 60.0  # [s] wall-clock planning budget per scene
STATUSES = (
    "validated", "budget_exhausted", "no_path", "ocp_failed", "segment_failed", "validation_failed",
    "attempts_exhausted", "unsupported_vehicle", "start_in_collision", "goal_in_collision", "error",
)


def _finite_or_none(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@dataclass(frozen=True, eq=False)
class PlannerResult:
    """Outcome of :meth:`Planner.plan`; see the module docstring for ``status``.

    ``grounded`` is what the trajectory was validated against; ``timing`` [s] has ``total`` and
    planner-specific parts; ``diagnostics`` is planner-specific and JSON-ready; ``attempts`` are
    the SE-LLM-OCP attempt records as dicts (empty otherwise). ``plan`` (a sparse plan, if the
    planner has one), ``segments`` (objects with ``to_dict(origin)``: segment / signed OCP
    results), ``decider`` and ``extra`` (further JSON keys) complete the JSON; ``raw`` keeps the
    planner's own result object (not serialised)."""

    planner: str
    success: bool
    status: str
    message: str
    trajectory: Trajectory | None
    grounded: tuple[GroundedSegment, ...]
    validation: ValidationReport | None
    metrics: Metrics | None
    timing: dict[str, float]
    diagnostics: dict[str, Any] = field(default_factory=dict)
    attempts: tuple[dict, ...] = ()
    plan: ManeuverPlan | None = None
    segments: tuple[Any, ...] = ()
    decider: dict | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    raw: Any = None

    def to_dict(self, scene: Scene) -> dict:
        """The result JSON (world frame): the keys of ``parkmind plan``'s output."""
        origin = scene.origin
        d = {
            "format": RESULT_FORMAT,
            "scene": scene.name,
            "success": self.success,
            "status": self.status,
            "message": self.message,
            "plan": None if self.plan is None else plan_to_dict(self.plan, scene),
            "grounding": [terminal_region_dict(g, origin) for g in self.grounded],
            "trajectory": None if self.trajectory is None else self.trajectory.to_dict(origin),
            "validation": None if self.validation is None else self.validation.to_dict(origin),
            "metrics": None if self.metrics is None else {k: _finite_or_none(v) for k, v in self.metrics.to_dict().items()},
            "timing": dict(self.timing),
            "segments": [s.to_dict(origin) for s in self.segments],
            "planner": self.planner,
            "attempts": list(self.attempts),
            "diagnostics": dict(self.diagnostics),
        }
        if self.decider is not None:
            d["decider"] = self.decider
        for key, value in self.extra.items():
            d.setdefault(key, value)
        return d


@dataclass(frozen=True)
class Budget:
    """A wall-clock budget: ``start`` and ``deadline`` are ``time.perf_counter()`` values [s]."""

    start: float
    deadline: float

    @property
    def seconds(self) -> float:
        return self.deadline - self.start

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    @property
    def remaining(self) -> float:
        return max(0.0, self.deadline - time.perf_counter())

    @property
    def exhausted(self) -> bool:
        return time.perf_counter() >= self.deadline

    def as_deadline(self) -> Deadline:
        """The :class:`~parkmind.deadline.Deadline` of this budget."""
        return Deadline(self.deadline)


class Planner(ABC):
    """A parking planner: ``plan(scene, budget=...) -> PlannerResult`` (see the module docstring).

    Subclasses implement :meth:`_plan`; :meth:`plan` checks the budget, sets the solver
    deadline and turns domain errors into a failed result."""

    name: str = ""
    platforms: tuple[str, ...] = ("bicycle",)  # kinematic models (parkmind.kinematics) this planner supports

    def supports(self, vehicle) -> bool:
        """Whether this planner plans for ``vehicle``'s kinematic model."""
        return vehicle.kinematics in self.platforms

    def plan(self, scene: Scene, *, budget: float = DEFAULT_BUDGET) -> PlannerResult:
        """Plan ``scene`` within ``budget`` seconds of wall-clock time. Raises
        :class:`~parkmind.errors.UnsupportedPlatformError` (bad input, CLI exit 2) when the
        scene's vehicle is not one of :attr:`platforms`."""
        if isinstance(budget, bool) or not isinstance(budget, (int, float)) or not (math.isfinite(budget) and budget > 0):
            raise ConfigError(f"planning budget must be a finite number of seconds > 0, got {budget!r}")
        if not self.supports(scene.vehicle):
            raise UnsupportedPlatformError(
                f"planner {self.name!r} does not support vehicle {scene.vehicle.name!r} (kinematics "
                f"{scene.vehicle.kinematics!r}); it plans for {', '.join(self.platforms)}. "
                "Choose another planner (parkmind bench lists which support it) or vehicle."
            )
        t0 = time.perf_counter()
        b = Budget(t0, t0 + float(budget))
        try:
            with deadline_scope(b.deadline):
                result = self._plan(scene, b)
        except BudgetExhausted as exc:
            result = self.failure("budget_exhausted", str(exc), {})
        except ParkmindError as exc:
            result = self.failure("error", f"{type(exc).__name__}: {exc}", {})
        timing = dict(result.timing)
        timing["total"] = time.perf_counter() - t0
        timing["budget"] = float(budget)
        return replace(result, timing=timing)

    @abstractmethod
    def _plan(self, scene: Scene, budget: Budget) -> PlannerResult:
        """Plan within ``budget`` (the solver deadline is already set)."""

    def describe(self) -> dict:
        """JSON-ready name and settings."""
        return {"name": self.name}

    # -- helpers for subclasses ------------------------------------------------------------------
    def failure(self, status: str, message: str, timing: dict, **kw) -> PlannerResult:
        """A failed result with no validated trajectory."""
        return PlannerResult(self.name, False, status, message, kw.pop("trajectory", None), kw.pop("grounded", ()),
                             None, None, dict(timing), **kw)

    def judged(self, scene: Scene, trajectory: Trajectory, grounded, timing: dict, *, terminal_errors: bool = True,
               validation: ValidationOptions = ValidationOptions(), **kw) -> PlannerResult:
        """Validate ``trajectory`` against ``grounded`` with the common validator and measure it;
        ``terminal_errors=False`` reports the terminal errors as not applicable (NaN, None in JSON)."""
        t = time.perf_counter()
        report = validate(scene, trajectory, tuple(grounded), validation)
        metrics = compute_metrics(trajectory, scene)
        if not terminal_errors:
            metrics = replace(metrics, terminal_position_error=math.nan, terminal_heading_error_deg=math.nan)
        timing = {**timing, "validation": time.perf_counter() - t}
        status = "validated" if report.ok else "validation_failed"
        message = kw.pop("message", None)
        message = message if report.ok and message else report.summary()
        return PlannerResult(self.name, report.ok, status, message, trajectory, tuple(grounded), report, metrics,
                             timing, **kw)
