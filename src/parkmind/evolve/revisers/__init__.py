"""Knowledge revisers by name: ``geometric`` (deterministic, from the failure evidence) and
``openai`` (a knowledge-revision LLM on any OpenAI-compatible server); a plugin is
``module:attribute``, a class or callable that returns a :class:`KnowledgeReviser`."""

from __future__ import annotations

from typing import Any

from parkmind.errors import ConfigError
from parkmind.evolve.revisers.base import KnowledgeReviser, Revision, RevisionRequest
from parkmind.plugins import load_object

REVISERS = {
    "geometric": "parkmind.evolve.revisers.geometric:GeometricReviser",
    "openai": "parkmind.evolve.revisers.openai:OpenAIReviser",
}


def make_reviser(name: str = "geometric", **options: Any) -> KnowledgeReviser:
    """Build a reviser by registry name or ``module:attribute`` with its ``options``
    (``openai``: ``base_url``, ``model``, ``timeout``, ``max_retries``, ...)."""
    spec = REVISERS.get(name, name if ":" in name else None)
    if spec is None:
        raise ConfigError(f"unknown reviser {name!r}; choose one of {', '.join(REVISERS)} or 'module:attribute'")
    factory = load_object(spec, "reviser")
    try:
        reviser = factory(**{k: v for k, v in options.items() if v is not None})
    except TypeError as exc:
        raise ConfigError(f"reviser {name!r}: {exc}") from None
    if not isinstance(reviser, KnowledgeReviser):
        raise ConfigError(f"reviser {name!r} built {type(reviser).__name__}, not a KnowledgeReviser")
    return reviser


__all__ = ["REVISERS", "KnowledgeReviser", "Revision", "RevisionRequest", "make_reviser"]
