"""The online loop of SE-LLM-OCP (paper §III-A, Fig. 1): decide → ground → sequential OCPs →
validate; on failure, feedback → revise; at most ``max_attempts`` attempts.

Every attempt is recorded (:class:`AttemptRecord`): the proposal with its rationales (or why
there was none), the grounded plan, the per-segment solver results, the validation errors and
the feedback text. With ``feedback=False`` (the paper's "w/o failure feedback" ablation) later
proposals get no diagnostics but the same attempt budget. Knowledge is retrieved once per run
from a fixed knowledge-base version (the empty base by default; callers such as ``parkmind plan``
pass the shipped evolved base): the retrieved entries, with their scores and matched predicates,
are what every decision step receives and what the result records (``knowledge_retrieved``).

Nothing raises out of :func:`run_online` for bad decider output: a proposal without a plan, a
decider that raises, or a solver back-end error each become a failed attempt.

Progress (optional): ``run_online(..., progress=callback)`` calls ``callback(event)`` with a
JSON-ready dict (world frame) as the run goes: ``{"event": "attempt_started", "attempt",
"max_attempts"}``, ``{"event": "proposal", "attempt", "plan" (segments with their rationales, or
None), "error", "notes", "decide_time"}``, ``{"event": "segment_solved", "attempt", "segment",
"segments", "success", "status", "iterations", "solve_time", "summary", "trajectory"}`` and
``{"event": "attempt_finished", "attempt", "success", "status", "message", "feedback"}``. The
web server streams them; the loop itself does not depend on them.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field, replace
from typing import Callable

from parkmind.deadline import Deadline, deadline_scope
from parkmind.decision.base import Decider, DecisionContext, FailureEvidence, Feedback, Proposal
from parkmind.decision.evidence import describe_evidence, evidence_from_proposal, evidence_from_result
from parkmind.errors import ConfigError, ParkmindError
from parkmind.knowledge.base import EMPTY, KnowledgeBase
from parkmind.ocp.budgeted import budgeted
from parkmind.ocp.sequential import PlanOptions, PlanResult, solve_plan
from parkmind.plan.schema import plan_to_dict
from parkmind.scene.scene import Scene

MAX_ATTEMPTS = 3  # the paper's attempt budget


@dataclass(frozen=True)
class OnlineOptions:
    """Settings of the online loop; ``plan`` holds the system-defined low-level settings."""

    max_attempts: int = MAX_ATTEMPTS
    feedback: bool = True  # False: the "w/o failure feedback" ablation
    plan: PlanOptions = field(default_factory=PlanOptions)
    time_budget: float | None = None  # [s] the run's deadline (parkmind.deadline): every layer stops at it

    def __post_init__(self) -> None:
        if not isinstance(self.max_attempts, int) or self.max_attempts < 1:
            raise ConfigError(f"max_attempts must be an integer >= 1, got {self.max_attempts!r}")


@dataclass(frozen=True, eq=False)
class AttemptRecord:
    """One attempt: proposal, its solution (if a plan was proposed), and the feedback it produced."""

    index: int
    proposal: Proposal
    result: PlanResult | None
    evidence: FailureEvidence | None
    feedback: Feedback | None
    timing: dict[str, float]  # [s] decide, solve, feedback
    error: str | None = None  # a decider/solver exception, with traceback

    @property
    def success(self) -> bool:
        return self.result is not None and self.result.success

    def to_dict(self, scene: Scene) -> dict:
        res = self.result
        return {
            "index": self.index,
            "success": self.success,
            "status": res.status if res is not None else "no_plan",
            "plan": None if self.proposal.plan is None else plan_to_dict(self.proposal.plan, scene),
            "proposal_error": self.proposal.error,
            "proposal_notes": list(self.proposal.notes),
            "grounding": None if res is None else res.to_dict(scene)["grounding"],
            "segments": [] if res is None else [s.to_dict(scene.origin) for s in res.segments],
            "validation": None if res is None or res.validation is None else res.validation.to_dict(scene.origin),
            "evidence": None if self.evidence is None else self.evidence.to_dict(),
            "feedback": None if self.feedback is None else self.feedback.text,
            "llm_calls": [c.to_dict() for c in self.proposal.calls]
            + ([c.to_dict() for c in self.feedback.calls] if self.feedback else []),
            "timing": dict(self.timing),
            "error": self.error,
        }


@dataclass(frozen=True, eq=False)
class OnlineResult:
    """Outcome of :func:`run_online`. ``final`` is the validated PlanResult, else the last one
    that was solved (None if no attempt produced a plan)."""

    success: bool
    status: str  # "validated" or "attempts_exhausted" / "budget_exhausted"
    decider: dict
    knowledge_version: str
    attempts: tuple[AttemptRecord, ...]
    final: PlanResult | None
    timing: dict[str, float]
    retrieved: tuple = ()  # the knowledge.retrieval.Retrieved entries every decision step received

    @property
    def message(self) -> str:
        """One line: the final result's message, else the last proposal's error; with the
        number of attempts when the time budget ran out."""
        if self.final is not None:
            text = self.final.message
        else:
            text = self.attempts[-1].proposal.error if self.attempts else "no attempt was made"
        if self.status == "budget_exhausted" and not self.success:
            text = f"time budget exhausted after {len(self.attempts)} attempt(s); {text}"
        return text or self.status

    def to_dict(self, scene: Scene) -> dict:
        """The result JSON of ``parkmind plan``: the low-level result of ``final`` (or nulls)
        extended with ``attempts``, ``decider`` and ``knowledge_version``."""
        if self.final is not None:
            d = self.final.to_dict(scene)
        else:
            d = {"scene": scene.name, "plan": None, "grounding": None, "trajectory": None, "validation": None,
                 "metrics": None, "segments": [], "failed_segment": None, "backtracked": [],
                 "joined": []}
        d.update({
            "success": self.success,
            "status": self.status if not self.success else "validated",
            "message": self.message,
            "planner": "se-llm-ocp",
            "decider": self.decider,
            "knowledge_version": self.knowledge_version,
            "knowledge_retrieved": [r.to_dict() for r in self.retrieved],
            "attempts": [a.to_dict(scene) for a in self.attempts],
            "timing": dict(self.timing),
        })
        return d


def _safe_propose(decider: Decider, scene: Scene, ctx: DecisionContext) -> tuple[Proposal, str | None]:
    try:
        return decider.propose(scene, ctx), None
    except Exception as exc:  # noqa: BLE001 - a decider bug must not lose the run
        tb = traceback.format_exc()
        return Proposal(plan=None, error=f"decider {decider.name} raised {type(exc).__name__}: {exc}"), tb


def _safe_feedback(decider: Decider, scene: Scene, ev: FailureEvidence, ctx: DecisionContext) -> Feedback:
    try:
        return decider.feedback(scene, ev, ctx)
    except Exception as exc:  # noqa: BLE001
        return Feedback(text=describe_evidence(ev) + f"\n(feedback step raised {type(exc).__name__}: {exc})", evidence=ev)


def _segment_event(scene: Scene, attempt: int, count: int, res) -> dict:
    return {"event": "segment_solved", "attempt": attempt, "segment": res.segment, "segments": count,
            "success": res.success, "status": res.status, "iterations": res.iterations,
            "solve_time": res.solve_time, "summary": res.diagnostics.summary,
            "trajectory": res.trajectory.to_dict(scene.origin)}


def run_online(scene: Scene, decider: Decider, options: OnlineOptions = OnlineOptions(),
               knowledge: KnowledgeBase = EMPTY, *, progress: Callable[[dict], None] | None = None) -> OnlineResult:
    """Plan ``scene`` with ``decider`` in at most ``options.max_attempts`` attempts; ``progress``
    receives the events of the module docstring.

    ``options.time_budget`` (and any enclosing :func:`parkmind.deadline.deadline_scope`) is a
    deadline: the decider, the segment OCPs (IPOPT made deadline-aware), the feedback step and
    each LLM request stop at it; the run then ends with the status ``budget_exhausted`` and keeps
    every attempt made so far (the last solved result as ``final``)."""
    with deadline_scope(Deadline.after(options.time_budget)) as deadline:
        return _run_online(scene, decider, replace(options, plan=budgeted(options.plan)), knowledge, progress,
                           deadline)


def _run_online(scene: Scene, decider: Decider, options: OnlineOptions, knowledge: KnowledgeBase,
                progress: Callable[[dict], None] | None, deadline: Deadline) -> OnlineResult:
    emit = progress if progress is not None else (lambda event: None)
    t_start = time.perf_counter()
    entries = knowledge.retrieve(scene)
    history: list[tuple[dict | None, Feedback | None]] = []
    attempts: list[AttemptRecord] = []
    final: PlanResult | None = None
    status = "attempts_exhausted"
    for k in range(options.max_attempts):
        if deadline.expired():
            status = "budget_exhausted"
            break
        ctx = DecisionContext(attempt=k, max_attempts=options.max_attempts, knowledge=entries,
                              history=tuple(history), feedback_enabled=options.feedback)
        emit({"event": "attempt_started", "attempt": k, "max_attempts": options.max_attempts})
        t0 = time.perf_counter()
        proposal, error = _safe_propose(decider, scene, ctx)
        t_decide = time.perf_counter() - t0
        emit({"event": "proposal", "attempt": k, "error": proposal.error, "notes": list(proposal.notes),
              "plan": None if proposal.plan is None else plan_to_dict(proposal.plan, scene), "decide_time": t_decide})
        result = None
        t_solve = 0.0
        if proposal.plan is not None:
            t1 = time.perf_counter()
            count = len(proposal.plan.segments)
            on_segment = None if progress is None else (
                lambda res, k=k, count=count: emit(_segment_event(scene, k, count, res)))
            try:
                result = solve_plan(scene, proposal.plan, options.plan, on_segment=on_segment)
            except ParkmindError as exc:
                error = traceback.format_exc()
                proposal = Proposal(plan=proposal.plan, error=f"solver set-up failed: {exc}", raw=proposal.raw,
                                    calls=proposal.calls, notes=proposal.notes)
            t_solve = time.perf_counter() - t1
            final = result if result is not None else final
        if result is not None and result.success:
            attempts.append(AttemptRecord(k, proposal, result, None, None,
                                          {"decide": t_decide, "solve": t_solve, "feedback": 0.0}, error))
            emit({"event": "attempt_finished", "attempt": k, "success": True, "status": result.status,
                  "message": result.message, "feedback": None})
            status = "validated"
            break
        evidence = (evidence_from_result(k, result, scene) if result is not None
                    else evidence_from_proposal(k, proposal))
        t2 = time.perf_counter()
        last = k == options.max_attempts - 1 or deadline.expired()
        feedback = None if (last or not options.feedback) else _safe_feedback(decider, scene, evidence, ctx)
        t_fb = time.perf_counter() - t2
        attempts.append(AttemptRecord(k, proposal, result, evidence, feedback,
                                      {"decide": t_decide, "solve": t_solve, "feedback": t_fb}, error))
        emit({"event": "attempt_finished", "attempt": k, "success": False,
              "status": result.status if result is not None else "no_plan",
              "message": result.message if result is not None else proposal.error,
              "feedback": None if feedback is None else feedback.text})
        plan_dict = None if proposal.plan is None else plan_to_dict(proposal.plan, scene)
        history.append((plan_dict, feedback))
        if deadline.expired():
            status = "budget_exhausted"
            break
    total = time.perf_counter() - t_start
    timing = {
        "total": total,
        "decide": sum(a.timing["decide"] for a in attempts),
        "solve": sum(a.timing["solve"] for a in attempts),
        "feedback": sum(a.timing["feedback"] for a in attempts),
    }
    return OnlineResult(status == "validated", status, decider.describe(), knowledge.version, tuple(attempts),
                        final, timing, entries)
