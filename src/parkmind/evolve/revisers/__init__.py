"""Knowledge revisers by name: ``geometric`` (deterministic, from the failure evidence) and
``openai`` (a knowledge-revision LLM on any OpenAI-compatible server); a plugin is
``module:attribute``, a class or callable that returns a :class:`KnowledgeReviser`."""

from __future__ import annotations

import importlib
from typing import Any

from parkmind.errors import ConfigError
from parkmind.evolve.revisers.base import KnowledgeReviser, Revision, RevisionRequest

REVISERS = {
    "geometric": "parkmind.evolve.revisers.geometric:GeometricReviser",
    "openai": "parkmind.evolve.revisers.openai:OpenAIReviser",
}


def _load(spec: str):
    module_name, _, attr = spec.partition(":")
    try:
        obj = importlib.import_module(module_name)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"reviser {spec!r}: cannot import it ({exc}); give one of {', '.join(REVISERS)} or "
                          "'module:attribute'") from None
    return obj


def make_reviser(name: str = "geometric", **options: Any) -> KnowledgeReviser:
    """Build a reviser by registry name or ``module:attribute`` with its ``options``
    (``openai``: ``base_url``, ``model``, ``timeout``, ``max_retries``, ...)."""
    spec = REVISERS.get(name, name if ":" in name else None)
    if spec is None:
        raise ConfigError(f"unknown reviser {name!r}; choose one of {', '.join(REVISERS)} or 'module:attribute'")
    factory = _load(spec)
    try:
        reviser = factory(**{k: v for k, v in options.items() if v is not None})
    except TypeError as exc:
        raise ConfigError(f"reviser {name!r}: {exc}") from None
    if not isinstance(reviser, KnowledgeReviser):
        raise ConfigError(f"reviser {name!r} built {type(reviser).__name__}, not a KnowledgeReviser")
    return reviser


__all__ = ["REVISERS", "KnowledgeReviser", "Revision", "RevisionRequest", "make_reviser"]
