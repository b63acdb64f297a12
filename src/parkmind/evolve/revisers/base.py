"""The reviser interface of the offline loop: a failure dossier in, a knowledge delta out.

One revision step: ``revise(request) -> Revision``. A reviser never raises for what it was
given or what its server did: a malformed reply, an unsafe delta, a timeout or simply having
nothing more to propose is a :class:`Revision` without a delta and with ``error`` saying why —
the loop records it as a rejected candidate and moves on.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

from parkmind.evolve.dossier import DossierItem
from parkmind.knowledge.base import KnowledgeBase
from parkmind.knowledge.delta import Delta


@dataclass(frozen=True)
class RevisionRequest:
    """What a reviser sees: the ``trigger`` failure, the retained base, the ``earlier``
    candidates for this trigger (each ``{"candidate", "delta", "outcome", "reason"}``), related
    dossier items (failures of other scenes of the same goal kind, newest first), the number of
    the candidate being made, and the decider's default segment cap."""

    trigger: DossierItem
    knowledge: KnowledgeBase
    earlier: tuple[dict, ...] = ()
    related: tuple[DossierItem, ...] = ()
    candidate: int = 0
    max_segments: int = 8


@dataclass(frozen=True)
class Revision:
    """A reviser's answer: a delta, or None with ``error``. ``exhausted`` means the reviser has
    nothing more to propose for this trigger (the loop moves to the next failure); ``raw`` is
    the reply text or how the delta was derived; ``calls`` are LLM calls (dicts, no secrets)."""

    delta: Delta | None
    error: str | None = None
    raw: str | None = None
    calls: tuple[dict, ...] = field(default_factory=tuple)
    exhausted: bool = False


class KnowledgeReviser(ABC):
    """Proposes knowledge deltas from failure dossiers."""

    name: str = "reviser"
    deterministic: bool = True

    @abstractmethod
    def revise(self, request: RevisionRequest) -> Revision:
        """One candidate delta for ``request`` (never raises for bad input or server faults)."""

    def describe(self) -> dict:
        """What to record about this reviser (no secrets)."""
        return {"name": self.name, "deterministic": self.deterministic}
