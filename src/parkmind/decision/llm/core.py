"""The logic shared by the ``openai`` and the ``replay`` decider: build the request, exchange it,
check the reply, record the call.

:class:`ChatDecider` implements :class:`~parkmind.decision.base.Decider` on top of one abstract
method, ``_complete(request) -> ChatOutcome``: the live server for
:class:`~parkmind.decision.llm.openai_decider.OpenAIDecider`, the transcript for
:class:`~parkmind.decision.llm.replay.ReplayDecider`. Everything else -- messages, the
``response_format`` fallback, reply checks, feedback, the recorded :class:`LLMCall` -- is this
one code path, so a replay rebuilds the very requests (and hashes) of the recorded run.

``response_format``:

* ``"json_schema"``: every decision request carries ``{"type": "json_schema", "json_schema":
  {"name": "maneuver_plan", "schema": plan_json_schema(), "strict": false}}``;
* ``"none"``: no ``response_format``; the prompt alone asks for the JSON;
* ``"auto"`` (default): as ``json_schema`` until the server answers 400/422 naming the response
  format; then the same messages are sent again without it (not an attempt; both calls are
  recorded) and the decider stays in prompt-only mode for its lifetime.

The prompt always carries the JSON instructions, whatever the mode. Feedback requests never set
``response_format`` (the diagnosis is plain text).
"""

from __future__ import annotations

import math
import weakref
from abc import abstractmethod
from dataclasses import asdict, dataclass, fields
from typing import Any, Literal

from parkmind.decision.base import Decider, DecisionContext, FailureEvidence, Feedback, LLMCall, Proposal
from parkmind.decision.evidence import describe_evidence
from parkmind.decision.llm.client import ChatOutcome, ChatRequest
from parkmind.decision.llm.messages import (
    FEEDBACK_MAX_WORDS,
    IMAGE_SIZE_PX,
    PromptSet,
    build_decision_messages,
    build_feedback_messages,
)
from parkmind.decision.llm.reply import MAX_ANCHOR_PENETRATION, check_reply, strip_thinking
from parkmind.decision.llm.transcript import TranscriptWriter, elide_images
from parkmind.errors import ConfigError
from parkmind.ocp.grounding import GroundingParams
from parkmind.plan.schema import plan_json_schema
from parkmind.scene.scene import Scene
from parkmind.viz.limits import MAX_SIZE_PX, MIN_SIZE_PX

ResponseFormat = Literal["auto", "json_schema", "none"]
RESPONSE_FORMATS = ("auto", "json_schema", "none")
DEFAULT_TEMPERATURE = 0.0  # [-] as repeatable as the server allows; None omits the parameter
SCHEMA_NAME = "maneuver_plan"


@dataclass(frozen=True)
class LLMSettings:
    """Everything that shapes a request (recorded in the transcript header so that a replay can
    rebuild the same requests). ``temperature=None`` sends no temperature (for models that only
    accept their default)."""

    model: str
    image: bool = True
    temperature: float | None = DEFAULT_TEMPERATURE
    response_format: ResponseFormat = "auto"
    decision_template: str = "decision.v2"
    feedback_template: str = "feedback.v1"
    scene_template: str = "scene.v1"
    image_size_px: int = IMAGE_SIZE_PX  # [px]
    rho_cap: float = GroundingParams().rho_cap  # [m] cap of the rho shown at start and goal
    max_anchor_penetration: float = MAX_ANCHOR_PENETRATION  # [m] deeper anchor overlaps are rejected
    feedback_max_words: int = FEEDBACK_MAX_WORDS  # [-]

    def __post_init__(self) -> None:
        if not isinstance(self.model, str) or not self.model.strip():
            raise ConfigError(f"model must be a non-empty string, got {self.model!r}")
        if not isinstance(self.image, bool):
            raise ConfigError(f"image must be a bool, got {self.image!r}")
        t = self.temperature
        if t is not None and (isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) or t < 0):
            raise ConfigError(f"temperature must be None or a finite number >= 0, got {t!r}")
        if self.response_format not in RESPONSE_FORMATS:
            raise ConfigError(f"response_format must be one of {', '.join(RESPONSE_FORMATS)}, got {self.response_format!r}")
        v = self.image_size_px
        if isinstance(v, bool) or not isinstance(v, int) or not MIN_SIZE_PX <= v <= MAX_SIZE_PX:
            raise ConfigError(f"image_size_px must be an integer from {MIN_SIZE_PX} to {MAX_SIZE_PX} px "
                              f"(parkmind.viz.limits), got {v!r}")
        v = self.feedback_max_words
        if isinstance(v, bool) or not isinstance(v, int) or v < 16:
            raise ConfigError(f"feedback_max_words must be an integer >= 16, got {v!r}")
        for name in ("rho_cap", "max_anchor_penetration"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ConfigError(f"{name} must be a finite number >= 0 [m], got {v!r}")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict, **overrides: Any) -> "LLMSettings":
        known = {f.name for f in fields(cls)}
        values = {k: v for k, v in data.items() if k in known}
        values.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**values)


def _feedback_check(outcome: ChatOutcome) -> tuple[str, str | None, str]:
    """``(status, error, diagnosis)`` of a feedback reply."""
    if outcome.refusal:
        return "refusal", f"the feedback model refused: {outcome.refusal[:200]}", ""
    text = strip_thinking(outcome.content or "").strip()
    if not text:
        return "empty", "the feedback reply was empty", ""
    return "ok", None, text


class ChatDecider(Decider):
    """A decider driven by a chat-completion exchange (see module docstring)."""

    name = "llm"
    deterministic = False

    def __init__(self, settings: LLMSettings, *, transcript: TranscriptWriter | None = None):
        self.settings = settings
        self.prompts = PromptSet.load(settings.decision_template, settings.feedback_template, settings.scene_template)
        self._transcript = transcript
        self._format_fallback = False
        self._images: "weakref.WeakKeyDictionary[Scene, bytes]" = weakref.WeakKeyDictionary()

    # -- hooks ----------------------------------------------------------------------------------------
    @abstractmethod
    def _complete(self, request: ChatRequest) -> ChatOutcome:
        """Exchange one request (server or transcript); never raises for server trouble."""

    def _session_header(self) -> dict:
        return {"decider": self.describe(), "settings": self.settings.to_dict(), "templates": self.prompts.describe()}

    # -- state ----------------------------------------------------------------------------------------
    @property
    def response_format_active(self) -> str:
        """``json_schema`` or ``none``: what the next decision request will use."""
        mode = self.settings.response_format
        return "none" if mode == "none" or (mode == "auto" and self._format_fallback) else "json_schema"

    def _response_format(self) -> dict | None:
        if self.response_format_active == "none":
            return None
        return {"type": "json_schema", "json_schema": {"name": SCHEMA_NAME, "schema": plan_json_schema(), "strict": False}}

    def _image(self, scene: Scene) -> bytes | None:
        if not self.settings.image:
            return None
        png = self._images.get(scene)
        if png is None:
            from parkmind.viz import scene_png_bytes  # matplotlib only when an image is wanted

            png = scene_png_bytes(scene, size_px=self.settings.image_size_px)
            self._images[scene] = png
        return png

    def describe(self) -> dict:
        s = self.settings
        return {"name": self.name, "deterministic": self.deterministic, "model": s.model, "image": s.image,
                "temperature": s.temperature, "response_format": s.response_format,
                "response_format_active": self.response_format_active,
                "templates": {k: v["id"] for k, v in self.prompts.describe().items()}}

    # -- one exchange ---------------------------------------------------------------------------------
    def _record(self, role: str, request: ChatRequest, outcome: ChatOutcome, status: str, error: str | None) -> LLMCall:
        call = LLMCall(role=role, model=request.model, request_hash=request.hash,
                       messages=elide_images(request.messages), response=outcome.content, usage=outcome.usage,
                       latency=outcome.latency, parse_status=status, error=error, retries=outcome.retries)
        if self._transcript is not None:
            if not self._transcript.session_written:
                self._transcript.write_session(self._session_header())
            self._transcript.write_call({
                **call.to_dict(),
                "request": {"response_format": request.response_format, "temperature": request.temperature},
                "outcome": outcome.to_dict(),
            })
        return call

    def _failed(self, role: str, request: ChatRequest, outcome: ChatOutcome) -> LLMCall:
        status = outcome.error_kind if outcome.error_kind in ("unsupported_response_format", "replay_miss") else "server_error"
        return self._record(role, request, outcome, status, outcome.failure_text())

    # -- Decider API ----------------------------------------------------------------------------------
    def propose(self, scene: Scene, context: DecisionContext) -> Proposal:
        s = self.settings
        messages = build_decision_messages(scene, context, self.prompts, image_png=self._image(scene), rho_cap=s.rho_cap)
        calls: list[LLMCall] = []
        notes: list[str] = []
        request = ChatRequest(s.model, messages, self._response_format(), s.temperature)
        outcome = self._complete(request)
        if outcome.error_kind == "unsupported_response_format" and s.response_format == "auto":
            calls.append(self._failed("decision", request, outcome))
            self._format_fallback = True
            notes.append(f"the server rejected response_format json_schema ({outcome.error}); "
                         "falling back to prompt-only JSON instructions for the rest of this run")
            request = ChatRequest(s.model, messages, None, s.temperature)
            outcome = self._complete(request)
        if not outcome.ok:
            calls.append(self._failed("decision", request, outcome))
            return Proposal(plan=None, error=outcome.failure_text(), calls=tuple(calls), notes=tuple(notes))
        if outcome.retries:
            notes.append(f"{outcome.retries} server fault(s) retried: " + " | ".join(outcome.retry_errors))
        check = check_reply(outcome.content, scene, refusal=outcome.refusal, finish_reason=outcome.finish_reason,
                            max_penetration=s.max_anchor_penetration)
        calls.append(self._record("decision", request, outcome, check.status, check.error))
        notes.extend(check.notes)
        raw = outcome.content if outcome.content is not None else outcome.refusal
        return Proposal(plan=check.plan, error=check.error, raw=raw, calls=tuple(calls), notes=tuple(notes))

    def feedback(self, scene: Scene, evidence: FailureEvidence, context: DecisionContext) -> Feedback:
        """The feedback LLM's diagnosis followed by the deterministic evidence description.

        A proposal-stage failure (no usable plan) needs no LLM: its message already says exactly
        what was wrong with the reply, so the description is the feedback. If the feedback call
        fails (server fault, empty reply, refusal) the description alone is the feedback and the
        failed call is recorded in ``Feedback.calls``."""
        description = describe_evidence(evidence)
        if evidence.stage == "proposal":
            return Feedback(text=description, evidence=evidence)
        s = self.settings
        messages = build_feedback_messages(scene, evidence, description, self.prompts, rho_cap=s.rho_cap,
                                           max_words=s.feedback_max_words)
        request = ChatRequest(s.model, messages, None, s.temperature)
        outcome = self._complete(request)
        if not outcome.ok:
            return Feedback(text=description, evidence=evidence, calls=(self._failed("feedback", request, outcome),))
        status, error, diagnosis = _feedback_check(outcome)
        call = self._record("feedback", request, outcome, status, error)
        if status != "ok":
            return Feedback(text=description, evidence=evidence, calls=(call,))
        text = self.prompts.feedback.render("feedback_text", diagnosis=diagnosis, evidence=description)
        return Feedback(text=text, evidence=evidence, calls=(call,))
