"""The ``openai`` decider: the paper's decision and feedback LLM behind any OpenAI-compatible
chat-completions server (hosted OpenAI, vLLM, Ollama, llama.cpp server, ...).

API key: the ``api_key`` argument, else the ``PARKMIND_API_KEY`` environment variable, else
``OPENAI_API_KEY``; if none is set, the placeholder :data:`PLACEHOLDER_API_KEY` is sent (local
servers without authentication accept any bearer token; a server that wants a key answers 401,
which is reported at once, not retried). The key is handed to the ``openai`` client and nowhere
else: it is not an attribute of the decider, not in ``repr``/``describe()``, not in messages,
transcripts, results or error texts (those are scrubbed). Never keep a key in a file in the repo.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from parkmind.decision.base import DeciderOptions
from parkmind.decision.llm.client import ChatOutcome, ChatRequest, OpenAIChatClient, RetryPolicy, safe_url
from parkmind.decision.llm.core import DEFAULT_TEMPERATURE, ChatDecider, LLMSettings, ResponseFormat
from parkmind.decision.llm.transcript import TranscriptWriter
from parkmind.errors import ConfigError

API_KEY_ENV = ("PARKMIND_API_KEY", "OPENAI_API_KEY")  # looked up in this order
PLACEHOLDER_API_KEY = "sk-no-key-required"  # sent when no key is configured (local servers)
DEFAULT_TIMEOUT = 60.0  # [s] per HTTP request


def resolve_api_key(api_key: str | None = None) -> tuple[str, str]:
    """``(key, source)``: source is ``argument``, an environment variable name, or ``placeholder``."""
    if api_key:
        return api_key, "argument"
    for var in API_KEY_ENV:
        value = os.environ.get(var, "").strip()
        if value:
            return value, var
    return PLACEHOLDER_API_KEY, "placeholder"


class OpenAIDecider(ChatDecider):
    """Decision + feedback LLM over the chat-completions API (see the package docs).

    ``max_retries``/``timeout`` bound the handling of server faults (retried with exponential
    backoff, never counted as attempts); ``retry`` replaces the whole :class:`RetryPolicy`
    (tests use millisecond backoffs). ``transcript`` appends every call to a JSONL file that
    :class:`~parkmind.decision.llm.replay.ReplayDecider` can replay. Further ``options`` are
    :class:`~parkmind.decision.llm.core.LLMSettings` fields (templates, image size, ...)."""

    name = "openai"
    deterministic = False
    records_transcript = True

    @classmethod
    def check_options(cls, options: DeciderOptions) -> None:
        if not options.base_url or not options.model:
            raise ConfigError("--decider openai needs --base-url (e.g. http://localhost:11434/v1) and --model")

    @classmethod
    def from_options(cls, options: DeciderOptions) -> "OpenAIDecider":
        cls.check_options(options)
        limits = {k: v for k, v in (("timeout", options.timeout), ("max_retries", options.retries)) if v is not None}
        return cls(options.base_url, options.model, image=options.image, transcript=options.record, **limits)

    @classmethod
    def identity(cls, name: str, options: DeciderOptions) -> dict:
        """The model and the image switch decide the outcome; the server URL does not."""
        return {"name": name, "model": options.model, "image": options.image}

    def __init__(self, base_url: str, model: str, *, api_key: str | None = None, image: bool = True,
                 timeout: float = DEFAULT_TIMEOUT, max_retries: int = 3,
                 temperature: float | None = DEFAULT_TEMPERATURE, response_format: ResponseFormat = "auto",
                 transcript: str | Path | None = None, retry: RetryPolicy | None = None, **options):
        if not isinstance(base_url, str) or not base_url.startswith(("http://", "https://")):
            raise ConfigError(f"base_url must be an http(s) URL such as http://localhost:11434/v1, got {base_url!r}")
        if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not math.isfinite(timeout) or timeout <= 0:
            raise ConfigError(f"timeout must be a finite number of seconds > 0, got {timeout!r}")
        try:
            settings = LLMSettings(model=model, image=image, temperature=temperature, response_format=response_format,
                                   **options)
            policy = retry if retry is not None else RetryPolicy(max_retries=max_retries)
        except TypeError as exc:
            raise ConfigError(f"OpenAIDecider: {exc}") from None
        except ValueError as exc:
            raise ConfigError(f"OpenAIDecider: {exc}") from None
        key, self._key_source = resolve_api_key(api_key)
        self._client = OpenAIChatClient(base_url, key, timeout=float(timeout), retry=policy)
        writer = None if transcript is None else TranscriptWriter(transcript, secrets=(key,))
        super().__init__(settings, transcript=writer)

    def __repr__(self) -> str:
        return f"OpenAIDecider(base_url={self._client.base_url!r}, model={self.settings.model!r})"

    @property
    def transcript_path(self) -> Path | None:
        return None if self._transcript is None else self._transcript.path

    def _complete(self, request: ChatRequest) -> ChatOutcome:
        return self._client.complete(request)

    def _session_header(self) -> dict:
        import openai

        from parkmind import __version__ as parkmind_version

        return {**super()._session_header(), "versions": {"parkmind": parkmind_version, "openai": openai.__version__}}

    def describe(self) -> dict:
        r = self._client.retry
        return {**super().describe(), "base_url": safe_url(self._client.base_url), "timeout": self._client.timeout,
                "max_retries": r.max_retries, "api_key_source": self._key_source}
