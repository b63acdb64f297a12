"""Knowledge entries and their retrieval (the hook the online loop uses)."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field

from parkmind.scene.scene import Scene


@dataclass(frozen=True, slots=True)
class KnowledgeEntry:
    """One decision principle: where it applies and what it allows or forbids.

    ``applies_to`` lists scene families (``"bay-reverse"``) or ``"*"``; ``scene_description``
    says in words which scenes it is about; ``allowed`` / ``forbidden`` are operations in words
    (for an LLM) that may also carry machine-readable tags the embedded decider understands, e.g.
    ``"final_mode:reverse"`` or ``"stage:open_side"`` (see ``docs/decision.md``).
    """

    id: str
    scene_description: str
    applies_to: tuple[str, ...] = ("*",)
    allowed: tuple[str, ...] = ()
    forbidden: tuple[str, ...] = ()

    def matches(self, scene: Scene) -> bool:
        return "*" in self.applies_to or scene.family in self.applies_to

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "KnowledgeEntry":
        return cls(
            id=str(data["id"]),
            scene_description=str(data.get("scene_description", "")),
            applies_to=tuple(data.get("applies_to", ("*",))),
            allowed=tuple(data.get("allowed", ())),
            forbidden=tuple(data.get("forbidden", ())),
        )


@dataclass(frozen=True)
class KnowledgeBase:
    """An immutable, versioned set of entries. ``version`` is a content hash, so a run can record
    exactly which knowledge it used."""

    entries: tuple[KnowledgeEntry, ...] = field(default_factory=tuple)

    @property
    def version(self) -> str:
        blob = json.dumps([e.to_dict() for e in self.entries], sort_keys=True).encode()
        return "kb-" + hashlib.sha256(blob).hexdigest()[:12]

    def retrieve(self, scene: Scene, limit: int = 8) -> tuple[KnowledgeEntry, ...]:
        """Entries that apply to ``scene`` (family match or ``*``), at most ``limit``."""
        return tuple(e for e in self.entries if e.matches(scene))[:limit]

    def __len__(self) -> int:
        return len(self.entries)


EMPTY = KnowledgeBase()
