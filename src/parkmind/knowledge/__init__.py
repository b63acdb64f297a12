"""Parking-decision knowledge (paper §III-B): entries with allowed and forbidden operations,
retrieved by the scene's geometric features.

:mod:`.features` computes the features, :mod:`.predicates` the conditions on them,
:mod:`.base` holds entries and the versioned base, :mod:`.retrieval` ranks entries for a scene,
:mod:`.store` reads and writes base files (atomically), :mod:`.delta` applies revisions, and
:mod:`.shipped` locates the evolved base that ships with parkmind (the default of the full
method; ``--kb empty`` is zero-shot). The offline loop that evolves a base is
:mod:`parkmind.evolve`.
"""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.knowledge.base": ("EMPTY", "KnowledgeBase", "KnowledgeEntry", "Provenance"),
    "parkmind.knowledge.predicates": ("Predicate",),
    "parkmind.knowledge.retrieval": ("Retrieved", "match", "retrieve"),
})

__all__ = ["EMPTY", "KnowledgeBase", "KnowledgeEntry", "Predicate", "Provenance", "Retrieved", "match", "retrieve"]
