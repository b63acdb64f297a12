"""The decider interface shared by the embedded ``geometric`` decider, the ``openai`` LLM
decider and the ``replay`` decider, and the records that flow between them and the online loop.

One decision step: ``propose(scene, context) -> Proposal``. One feedback step (after a solver or
validation failure): ``feedback(scene, evidence, context) -> Feedback`` — the paper's feedback
LLM; the geometric decider writes its diagnosis itself. A proposal that holds no usable plan
(malformed reply, refusal, server down) is a normal outcome: ``plan is None`` and ``error`` says
why; the loop counts it as a failed attempt.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from parkmind.knowledge.base import KnowledgeEntry
from parkmind.plan.types import ManeuverPlan
from parkmind.scene.scene import Scene

Stage = Literal["proposal", "solve", "validate"]


@dataclass(frozen=True)
class LLMCall:
    """One recorded chat-completion call (also written to the transcript JSONL).

    ``messages`` never contain secrets; image data URIs may be elided to their hash."""

    role: Literal["decision", "feedback"]
    model: str
    request_hash: str
    messages: list[dict[str, Any]]
    response: str | None
    usage: dict[str, int] | None
    latency: float  # [s]
    parse_status: str  # "ok", "malformed_json", "schema_error", "refusal", "empty", "server_error", ...
    error: str | None = None
    retries: int = 0

    def to_dict(self) -> dict:
        return {
            "role": self.role, "model": self.model, "request_hash": self.request_hash,
            "messages": self.messages, "response": self.response, "usage": self.usage,
            "latency": self.latency, "parse_status": self.parse_status, "error": self.error,
            "retries": self.retries,
        }


@dataclass(frozen=True)
class FailureEvidence:
    """What went wrong in one attempt, in world coordinates, for the feedback step.

    ``stage``: ``proposal`` (no usable plan: ``message`` says why), ``solve`` (segment
    ``failed_segment`` did not solve: ``segment_status`` and ``worst`` — the most violated
    constraint as a dict with kind, amount, step, time, pose, obstacle, edge, clearance),
    ``validate`` (all segments solved; ``validation_errors`` lists the validator's dicts).
    ``rationales`` maps failed segment indices to their rationale (the paper returns the failed
    segments' rationales with the evidence). ``start_pose`` / ``start_offset``: where a failed
    segment ``i > 0`` started, i.e. where segment ``i - 1`` ended inside its terminal region."""

    attempt: int
    stage: Stage
    message: str
    plan: dict | None = None  # the failed plan (world frame), as in plan files
    failed_segment: int | None = None
    segment_status: str | None = None
    worst: dict | None = None
    segment_summary: str = ""
    terminal_reached: bool | None = None
    terminal_position_error: float | None = None  # [m]
    terminal_heading_error: float | None = None  # [rad]
    validation_errors: tuple[dict, ...] = ()
    rationales: dict[int, str] = field(default_factory=dict)
    # where the failed segment really started: the previous segment's end (world frame) and its
    # offset from the previous anchor, position [m] and heading [rad] (None for segment 0)
    start_pose: tuple[float, float, float] | None = None
    start_offset: tuple[float, float] | None = None

    def to_dict(self) -> dict:
        return {k: (dict(v) if isinstance(v, dict) else list(v) if isinstance(v, tuple) else v)
                for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class Feedback:
    """The maneuver-level diagnosis the next decision step receives (``text``), with the
    structured evidence it was made from and any LLM calls it took."""

    text: str
    evidence: FailureEvidence
    calls: tuple[LLMCall, ...] = ()


@dataclass(frozen=True)
class DecisionContext:
    """Inputs of one decision step besides the scene.

    ``history`` holds the earlier attempts' (plan dict or None, feedback) pairs; with feedback
    disabled (the paper's ablation) the loop passes no feedback (``Feedback`` entries are None)
    but the same attempt index, so a decider can still vary its proposal."""

    attempt: int  # 0-based
    max_attempts: int
    knowledge: tuple[KnowledgeEntry, ...] = ()
    history: tuple[tuple[dict | None, Feedback | None], ...] = ()
    feedback_enabled: bool = True


@dataclass(frozen=True)
class Proposal:
    """A decider's answer: a validated plan, or ``None`` with the reason in ``error``."""

    plan: ManeuverPlan | None
    error: str | None = None
    raw: str | None = None  # the raw reply text (LLM) or a description of how it was derived
    calls: tuple[LLMCall, ...] = ()
    notes: tuple[str, ...] = ()  # decider-specific reasoning trace (e.g. candidate ranking)


@dataclass(frozen=True)
class DeciderOptions:
    """The options a decider is built from (``parkmind plan`` / ``bench`` flags of the same names):
    ``base_url`` and ``model`` of an OpenAI-compatible server, ``image`` (attach the scene picture),
    ``record`` (where a decider that writes a transcript writes it), ``transcript`` (what a
    decider that replays one reads), ``timeout`` and ``retries`` of an LLM request. A decider uses
    the ones it needs and ignores the others."""

    base_url: str | None = None
    model: str | None = None
    image: bool = True
    record: str | Path | None = None
    transcript: str | Path | None = None
    timeout: float | None = None  # [s] per LLM request; None: the decider's default (cut to the deadline)
    retries: int | None = None  # [-] retries of an LLM server fault; None: the decider's default


class Decider(ABC):
    """A maneuver decider. Implementations must never raise on bad LLM output or server faults:
    those become ``Proposal(plan=None, error=...)``.

    Construction by name goes through :func:`parkmind.decision.registry.make_decider`, which calls
    :meth:`from_options`; a decider of your own (``--decider module:Class``) overrides the class
    methods it needs. ``records_transcript``: it writes a transcript to ``options.record`` (the
    bench gives every run its own file); ``replays_transcript``: it needs ``options.transcript``."""

    name: str = "decider"
    deterministic: bool = True
    records_transcript: bool = False
    replays_transcript: bool = False

    @classmethod
    def check_options(cls, options: DeciderOptions) -> None:
        """Raise :class:`~parkmind.errors.ConfigError` for options this decider cannot be built
        from, without building it (the bench checks before any worker starts)."""
        return None  # default: every option set is acceptable

    @classmethod
    def from_options(cls, options: DeciderOptions) -> "Decider":
        """Build the decider from ``options`` (default: no options, ``cls()``)."""
        cls.check_options(options)
        return cls()

    @classmethod
    def identity(cls, name: str, options: DeciderOptions) -> dict:
        """What decides this decider's outcomes, for benchmark run keys: the registry ``name`` it
        was asked for, plus the options that matter (never a server URL or a secret)."""
        return {"name": name}

    def for_budget(self, seconds: float) -> "Decider":
        """This decider for one planning call of ``seconds`` (a decider with its own search cap
        returns a copy capped by the budget); default: itself."""
        return self

    @abstractmethod
    def propose(self, scene: Scene, context: DecisionContext) -> Proposal:
        """Propose a maneuver plan for ``scene`` (the last anchor must be the goal)."""

    @abstractmethod
    def feedback(self, scene: Scene, evidence: FailureEvidence, context: DecisionContext) -> Feedback:
        """Turn the evidence of a failed attempt into a maneuver-level diagnosis."""

    def describe(self) -> dict:
        """What to record about this decider in results (no secrets)."""
        return {"name": self.name, "deterministic": self.deterministic}
