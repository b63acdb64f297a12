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
) -> Decider:
    """Build a decider. ``record`` is where the ``openai`` decider writes its transcript;
    ``transcript`` is what ``replay`` reads. The API key comes from the environment only."""
    if name == "geometric":
        from parkmind.decision.geometric import GeometricDecider

        return GeometricDecider()
    if name == "openai":
        if not base_url or not model:
            raise ConfigError("--decider openai needs --base-url (e.g. http://localhost:11434/v1) and --model")
        from parkmind.decision.llm import OpenAIDecider

        return OpenAIDecider(base_url, model, image=image, transcript=record)
    if name == "replay":
        if transcript is None:
            raise ConfigError("--decider replay needs --transcript FILE (written by --record)")
        from parkmind.decision.llm import ReplayDecider

        return ReplayDecider(transcript)
    raise ConfigError(f"unknown decider {name!r}; choose one of {', '.join(DECIDERS)}")
