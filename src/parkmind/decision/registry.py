"""Deciders by name: ``geometric`` (embedded default), ``openai`` (any OpenAI-compatible
server), ``replay`` (a recorded transcript). Imports are lazy so the geometric path never loads
the ``openai`` package."""

from __future__ import annotations

from pathlib import Path

from parkmind.decision.base import Decider
from parkmind.errors import ConfigError

DECIDERS = ("geometric", "openai", "replay")


def make_decider(
    name: str = "geometric",
    *,
    base_url: str | None = None,
    model: str | None = None,
    image: bool = True,
    record: str | Path | None = None,
    transcript: str | Path | None = None,
    timeout: float | None = None,
    retries: int | None = None,
) -> Decider:
    """Build a decider. ``record`` is where the ``openai`` decider writes its transcript;
    ``transcript`` is what ``replay`` reads; ``timeout`` [s] per LLM request and ``retries`` of a
    server fault (``openai``; defaults of :class:`~parkmind.decision.llm.OpenAIDecider`; both are
    also cut to the planning deadline). The API key comes from the environment only."""
    if name == "geometric":
        from parkmind.decision.geometric import GeometricDecider

        return GeometricDecider()
    if name == "openai":
        if not base_url or not model:
            raise ConfigError("--decider openai needs --base-url (e.g. http://localhost:11434/v1) and --model")
        from parkmind.decision.llm import OpenAIDecider

        kwargs = {k: v for k, v in (("timeout", timeout), ("max_retries", retries)) if v is not None}
        return OpenAIDecider(base_url, model, image=image, transcript=record, **kwargs)
    if name == "replay":
        if transcript is None:
            raise ConfigError("--decider replay needs --transcript FILE (written by --record)")
        from parkmind.decision.llm import ReplayDecider

        return ReplayDecider(transcript)
    raise ConfigError(f"unknown decider {name!r}; choose one of {', '.join(DECIDERS)}")
