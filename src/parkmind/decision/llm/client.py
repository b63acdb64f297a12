"""One chat-completion exchange with an OpenAI-compatible server, with bounded retries.

:class:`ChatRequest` is what is sent (and hashed); :class:`ChatOutcome` is what came back, or why
nothing usable did. :class:`OpenAIChatClient` talks to the server through the official
``openai`` client (its own retries switched off: ``max_retries=0``) and retries *server faults*
itself, with exponential backoff (:class:`RetryPolicy`):

* retried: timeouts, connection errors (refused, reset, a body cut off before its
  Content-Length), HTTP 408/409/429 and 5xx, a 200 whose body is not JSON or has no
  ``choices``. The ``Retry-After`` header is honoured up to ``backoff_max``;
* not retried, reported at once: other 4xx (401/403 authentication, 404 wrong URL or model, a
  400 about the request). A 400/422 that names ``response_format`` / ``json_schema`` gets
  ``error_kind="unsupported_response_format"`` so that the decider can fall back.

Every try and every backoff fit the time left before the active planning deadline
(:mod:`parkmind.deadline`): a try's timeout is ``min(timeout, time left)``, and no try or wait
starts once it would end after the deadline (``error_kind="budget_exhausted"``).

Whatever the reply *says* is not judged here (see :mod:`parkmind.decision.llm.reply`).
The API key lives only inside the ``openai`` client object; error texts are scrubbed of it.
"""

from __future__ import annotations

import json
import math
import re
import time
from dataclasses import dataclass, field
from typing import Any, Callable
from urllib.parse import urlsplit, urlunsplit

from parkmind.deadline import current_deadline
from parkmind.decision.llm.transcript import canonical_request, request_hash
from parkmind.redact import redact_text, register_secret

MIN_TRY_TIME = 0.05  # [s] no request is sent with less time than this left before the deadline
RETRYABLE_STATUS = frozenset({408, 409, 429})  # plus every status >= 500
_RESPONSE_FORMAT = re.compile(r"response_format|json_schema|structured output|guided_json|grammar", re.IGNORECASE)
_IMAGE = re.compile(r"image|vision|multimodal|multi-modal", re.IGNORECASE)


@dataclass(frozen=True)
class RetryPolicy:
    """Bounded retries of server faults: at most ``max_retries`` repetitions after the first try,
    the k-th (0-based) after ``min(backoff_max, backoff_initial * backoff_factor**k)`` seconds."""

    max_retries: int = 3  # [-]
    backoff_initial: float = 1.0  # [s]
    backoff_factor: float = 2.0  # [-]
    backoff_max: float = 20.0  # [s]

    def __post_init__(self) -> None:
        if not isinstance(self.max_retries, int) or isinstance(self.max_retries, bool) or self.max_retries < 0:
            raise ValueError(f"max_retries must be an integer >= 0, got {self.max_retries!r}")
        for name in ("backoff_initial", "backoff_factor", "backoff_max"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")

    def delay(self, retry: int, retry_after: float | None = None) -> float:
        """Seconds to wait before retry number ``retry`` (0-based). [s]"""
        base = min(self.backoff_max, self.backoff_initial * self.backoff_factor**retry)
        if retry_after is not None and math.isfinite(retry_after) and retry_after > 0:
            base = max(base, min(retry_after, self.backoff_max))
        return base


@dataclass(frozen=True)
class ChatRequest:
    """A chat-completion request: the real messages (image data URIs included)."""

    model: str
    messages: list[dict]
    response_format: dict | None = None
    temperature: float | None = None

    def canonical(self) -> dict:
        return canonical_request(self.model, self.messages, self.response_format, self.temperature)

    @property
    def hash(self) -> str:
        return request_hash(self.canonical())

    def kwargs(self) -> dict:
        out: dict[str, Any] = {"model": self.model, "messages": self.messages}
        if self.response_format is not None:
            out["response_format"] = self.response_format
        if self.temperature is not None:
            out["temperature"] = self.temperature
        return out


@dataclass(frozen=True)
class ChatOutcome:
    """What one exchange produced. ``error`` is set (and ``content`` None) when no reply arrived;
    ``error_kind``: ``server_error`` (retries exhausted), ``http_error``, ``auth_error``,
    ``unsupported_response_format``, ``replay_miss``, ``budget_exhausted`` (the planning deadline
    left no time for a (further) try)."""

    content: str | None = None
    refusal: str | None = None
    finish_reason: str | None = None
    usage: dict[str, int] | None = None
    latency: float = 0.0  # [s] whole exchange, retries and backoff included
    retries: int = 0
    error: str | None = None
    error_kind: str | None = None
    status_code: int | None = None
    retry_errors: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return self.error is None

    def failure_text(self) -> str:
        """``Proposal.error`` for a failed exchange: ``server: ...`` or ``replay: ...``."""
        return self.error if self.error_kind == "replay_miss" else f"server: {self.error}"

    def to_dict(self) -> dict:
        return {"refusal": self.refusal, "finish_reason": self.finish_reason, "error_kind": self.error_kind,
                "status_code": self.status_code, "retry_errors": list(self.retry_errors)}


def safe_url(url: str) -> str:
    """``url`` without user info, query or fragment (they may carry credentials)."""
    try:
        parts = urlsplit(url)
    except ValueError:
        return "<unparsable url>"
    host = parts.hostname or ""
    if parts.port:
        host = f"{host}:{parts.port}"
    return urlunsplit((parts.scheme, host, parts.path, "", ""))


def _usage(resp: Any) -> dict[str, int] | None:
    usage = getattr(resp, "usage", None)
    if usage is None:
        return None
    out = {}
    for key in ("prompt_tokens", "completion_tokens", "total_tokens"):
        value = getattr(usage, key, None)
        if isinstance(value, int) and not isinstance(value, bool):
            out[key] = value
    return out or None


def _status_detail(exc: Any) -> str:
    body = getattr(exc, "body", None)
    if isinstance(body, dict):
        inner = body.get("error", body)
        msg = inner.get("message") if isinstance(inner, dict) else inner
        if msg:
            return str(msg)
    return str(getattr(exc, "message", exc))


def _retry_after(exc: Any) -> float | None:
    response = getattr(exc, "response", None)
    headers = getattr(response, "headers", None)
    if headers is None:
        return None
    try:
        return float(headers.get("retry-after"))
    except (TypeError, ValueError):
        return None


class OpenAIChatClient:
    """The ``openai`` SDK client plus our retry loop. ``sleep`` is injectable for tests."""

    def __init__(self, base_url: str, api_key: str, *, timeout: float = 60.0, retry: RetryPolicy = RetryPolicy(),
                 sleep: Callable[[float], None] = time.sleep):
        import openai  # imported here: the package is usable without ever loading the SDK

        self._openai = openai
        self.base_url = safe_url(base_url)
        self.timeout = float(timeout)
        self.retry = retry
        self._sleep = sleep
        self._secret = api_key
        register_secret(api_key)
        self._client = openai.OpenAI(base_url=base_url, api_key=api_key, timeout=self.timeout, max_retries=0)

    def __repr__(self) -> str:
        return f"OpenAIChatClient(base_url={self.base_url!r}, timeout={self.timeout!r})"

    def _scrub(self, text: str) -> str:
        return redact_text(text, (self._secret,) if self._secret else ())

    def _classify(self, exc: Exception, timeout: float | None = None) -> tuple[bool, str, str, int | None]:
        """``(retryable, message, error_kind, status_code)`` of an exception of the SDK."""
        o = self._openai
        if isinstance(exc, o.APITimeoutError):
            return True, f"request timed out after {self.timeout if timeout is None else timeout:.3g} s", "server_error", None
        if isinstance(exc, o.APIConnectionError):
            cause = exc.__cause__ or exc.__context__
            why = f"{type(cause).__name__}: {cause}" if cause is not None else str(exc)
            return True, f"connection to {self.base_url} failed ({why})", "server_error", None
        if isinstance(exc, o.APIStatusError):
            code = exc.status_code
            detail = _status_detail(exc)
            text = f"HTTP {code}: {detail}"
            if code in RETRYABLE_STATUS or code >= 500:
                return True, text, "server_error", code
            param = getattr(exc, "param", None)
            if code in (400, 422) and (param == "response_format" or _RESPONSE_FORMAT.search(detail)):
                return False, text, "unsupported_response_format", code
            if code in (401, 403):
                return False, (f"{text} (authentication failed: pass api_key or set PARKMIND_API_KEY or "
                               "OPENAI_API_KEY)"), "auth_error", code
            if code == 404:
                return False, (f"{text} (check base_url, which usually ends in /v1, and the model name)"), "http_error", code
            if code in (400, 422) and _IMAGE.search(detail):
                text += " (if the model cannot read images, switch the image off: image=False, CLI --no-image)"
            elif code in (400, 422) and "temperature" in detail.lower():
                text += " (if the model only accepts its default temperature, pass temperature=None)"
            return False, text, "http_error", code
        if isinstance(exc, (json.JSONDecodeError, o.APIResponseValidationError)):
            return True, f"invalid response body ({type(exc).__name__}: {exc})", "server_error", None
        return True, f"unexpected client error ({type(exc).__name__}: {exc})", "server_error", None

    def complete(self, request: ChatRequest) -> ChatOutcome:
        """Send ``request``; retry server faults per :attr:`retry`; never raises for server trouble."""
        t0 = time.perf_counter()
        deadline = current_deadline()
        errors: list[str] = []
        last_code = None
        for attempt in range(self.retry.max_retries + 1):
            retry_after = None
            left = deadline.remaining()
            if left < MIN_TRY_TIME:
                return self._out_of_time(t0, attempt, errors, last_code)
            timeout = min(self.timeout, left)
            try:
                resp = self._client.chat.completions.create(**request.kwargs(), timeout=timeout)
            except Exception as exc:  # noqa: BLE001 - every SDK/transport failure is classified
                retryable, message, kind, code = self._classify(exc, timeout)
                message = self._scrub(message)
                if not retryable:
                    return ChatOutcome(latency=time.perf_counter() - t0, retries=attempt, error=message,
                                       error_kind=kind, status_code=code, retry_errors=tuple(errors))
                errors.append(message)
                last_code = code
                retry_after = _retry_after(exc)
            else:
                choices = getattr(resp, "choices", None)
                message = getattr(choices[0], "message", None) if isinstance(choices, list) and choices else None
                if message is None:
                    errors.append("invalid response body (no choices[0].message)")
                    last_code = None
                else:
                    content = getattr(message, "content", None)
                    if content is not None and not isinstance(content, str):
                        content = json.dumps(content, ensure_ascii=False, default=str)
                    refusal = getattr(message, "refusal", None)
                    return ChatOutcome(
                        content=content, refusal=refusal if isinstance(refusal, str) and refusal else None,
                        finish_reason=getattr(choices[0], "finish_reason", None), usage=_usage(resp),
                        latency=time.perf_counter() - t0, retries=attempt, retry_errors=tuple(errors),
                    )
            if attempt < self.retry.max_retries:
                pause = self.retry.delay(attempt, retry_after)
                if pause + MIN_TRY_TIME > deadline.remaining():
                    return self._out_of_time(t0, attempt + 1, errors, last_code)
                self._sleep(pause)
        n = self.retry.max_retries
        return ChatOutcome(
            latency=time.perf_counter() - t0, retries=n, error_kind="server_error", status_code=last_code,
            error=f"{errors[-1]}; gave up after {n + 1} tr{'y' if n == 0 else 'ies'}", retry_errors=tuple(errors),
        )

    def _out_of_time(self, t0: float, tries: int, errors: list[str], code: int | None) -> ChatOutcome:
        last = f"; last error: {errors[-1]}" if errors else ""
        return ChatOutcome(latency=time.perf_counter() - t0, retries=max(tries - 1, 0), error_kind="budget_exhausted",
                           status_code=code, retry_errors=tuple(errors),
                           error=f"time budget exhausted after {tries} tr{'y' if tries == 1 else 'ies'}{last}")
