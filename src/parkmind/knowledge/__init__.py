"""Parking-decision knowledge (paper §III-B): entries with allowed and forbidden operations,
retrieved by the scene's geometric features.

:mod:`.features` computes the features, :mod:`.predicates` the conditions on them,
:mod:`.base` holds entries and the versioned base, :mod:`.retrieval` ranks entries for a scene,
:mod:`.store` reads and writes base files (atomically), :mod:`.delta` applies revisions, and
:mod:`.shipped` locates the evolved base that ships with parkmind (the default of the full
method; ``--kb empty`` is zero-shot). The offline loop that evolves a base is
:mod:`parkmind.evolve`.
"""

from parkmind.knowledge.base import EMPTY, KnowledgeBase, KnowledgeEntry, Provenance
from parkmind.knowledge.predicates import Predicate
from parkmind.knowledge.retrieval import Retrieved, match, retrieve

__all__ = ["EMPTY", "KnowledgeBase", "KnowledgeEntry", "Predicate", "Provenance", "Retrieved", "match", "retrieve"]
