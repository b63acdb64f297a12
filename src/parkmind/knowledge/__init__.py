"""Parking-decision knowledge base (paper §III-B): entries with allowed and forbidden operations.

The online loop retrieves entries through :meth:`KnowledgeBase.retrieve`; the default is the
empty base (zero-shot), as in the paper. Offline evolution comes with a later issue.
"""

from parkmind.knowledge.base import EMPTY, KnowledgeBase, KnowledgeEntry

__all__ = ["EMPTY", "KnowledgeBase", "KnowledgeEntry"]
