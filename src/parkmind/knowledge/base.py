"""Knowledge entries, their provenance, and the versioned knowledge base (paper §III-B).

An entry records where it applies — predicates over the scene's geometric features
(:mod:`.predicates`, :mod:`.features`) plus a description in words — and which operations it
allows or forbids, in words that an LLM reads and that may carry machine-readable tags for the
embedded decider (``"reverse in (final_mode:reverse)"``; the tag vocabulary is in
``docs/knowledge.md``). ``family`` lists scene families the entry was learnt on: a ranking hint
only, never a condition (a user's scene file and a TPCAP case have no family).

The base is immutable; its ``version`` is a content hash of the entries without their
provenance, so the same knowledge has the same version however it was produced, and every
result records exactly which knowledge it used. Retrieval is in :mod:`.retrieval`.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, replace
from typing import Any

from parkmind.errors import KnowledgeFormatError
from parkmind.knowledge.predicates import Predicate

ENTRY_KEYS = ("id", "scene_description", "when", "allowed", "forbidden", "family", "provenance")


@dataclass(frozen=True)
class Provenance:
    """Where an entry (in its current form) came from: the scene whose failure triggered it, the
    dossier record, the knowledge version it was promoted into (``version``, with its 1-based
    ``generation``), the operation (``add``, ``modify``, ``merge``), the reviser, the candidate
    number in the evolution log and the time of promotion (ISO 8601, UTC)."""

    trigger_scene: str
    dossier_id: str
    version: str = ""
    generation: int = 0
    operation: str = "add"
    reviser: str = ""
    candidate: int = -1
    created_at: str = ""

    def to_dict(self) -> dict:
        return dict(self.__dict__)

    @classmethod
    def from_dict(cls, data: Any) -> "Provenance":
        if not isinstance(data, dict):
            raise KnowledgeFormatError(f"provenance must be an object, got {data!r}")
        unknown = sorted(set(data) - set(cls.__dataclass_fields__))
        if unknown:
            raise KnowledgeFormatError(f"unknown provenance key(s) {unknown}")
        if "trigger_scene" not in data or "dossier_id" not in data:
            raise KnowledgeFormatError("provenance needs 'trigger_scene' and 'dossier_id'")
        try:
            return cls(**{k: (int(v) if k in ("generation", "candidate") else str(v)) for k, v in data.items()})
        except (TypeError, ValueError) as exc:
            raise KnowledgeFormatError(f"provenance: {exc}") from None


@dataclass(frozen=True)
class KnowledgeEntry:
    """One decision principle: where it applies (``when``, ``scene_description``) and what it
    allows or forbids. ``family`` is a retrieval hint (see the module docstring)."""

    id: str
    scene_description: str = ""
    when: tuple[Predicate, ...] = ()
    allowed: tuple[str, ...] = ()
    forbidden: tuple[str, ...] = ()
    family: tuple[str, ...] = ()
    provenance: Provenance | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id.strip():
            raise KnowledgeFormatError(f"an entry id must be a non-empty string, got {self.id!r}")
        for name in ("allowed", "forbidden", "family"):
            values = getattr(self, name)
            if isinstance(values, str) or not all(isinstance(v, str) for v in values):
                raise KnowledgeFormatError(f"entry {self.id}: '{name}' must be a list of strings, got {values!r}")
            object.__setattr__(self, name, tuple(values))
        if not isinstance(self.scene_description, str):
            raise KnowledgeFormatError(f"entry {self.id}: 'scene_description' must be a string")
        if isinstance(self.when, (str, Predicate)) or not all(isinstance(p, Predicate) for p in self.when):
            raise KnowledgeFormatError(f"entry {self.id}: 'when' must be a list of Predicate objects, got {self.when!r}")
        object.__setattr__(self, "when", tuple(self.when))

    def content(self) -> dict:
        """What the entry says (everything but provenance): the part the version hashes."""
        return {"id": self.id, "scene_description": self.scene_description,
                "when": [p.to_dict() for p in self.when], "allowed": list(self.allowed),
                "forbidden": list(self.forbidden), "family": list(self.family)}

    def to_dict(self) -> dict:
        d = self.content()
        d["provenance"] = None if self.provenance is None else self.provenance.to_dict()
        return d

    @classmethod
    def from_dict(cls, data: Any) -> "KnowledgeEntry":
        if not isinstance(data, dict):
            raise KnowledgeFormatError(f"an entry must be an object, got {type(data).__name__}")
        if "applies_to" in data:
            raise KnowledgeFormatError("'applies_to' (a family list) is no longer read: write the scenes an entry "
                                       "applies to as predicates in 'when' (see `parkmind scenes show SCENE` for the "
                                       "features) and keep families as a hint in 'family'")
        unknown = sorted(set(data) - set(ENTRY_KEYS))
        if unknown:
            raise KnowledgeFormatError(f"unknown entry key(s) {unknown}; allowed: {', '.join(ENTRY_KEYS)}")
        if "id" not in data:
            raise KnowledgeFormatError("each entry needs an 'id'")
        when = data.get("when", [])
        if not isinstance(when, list):
            raise KnowledgeFormatError(f"entry {data['id']}: 'when' must be a list of predicates")
        provenance = data.get("provenance")
        return cls(
            id=data["id"],
            scene_description=data.get("scene_description", ""),
            when=tuple(Predicate.from_dict(p) for p in when),
            allowed=_strings(data, "allowed"),
            forbidden=_strings(data, "forbidden"),
            family=_strings(data, "family"),
            provenance=None if provenance is None else Provenance.from_dict(provenance),
        )

    def with_provenance(self, provenance: Provenance | None) -> "KnowledgeEntry":
        return replace(self, provenance=provenance)


def _strings(data: dict, key: str) -> tuple[str, ...]:
    value = data.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise KnowledgeFormatError(f"entry {data.get('id')}: '{key}' must be a list of strings, got {value!r}")
    return tuple(value)


@dataclass(frozen=True)
class KnowledgeBase:
    """An immutable, versioned set of entries (ids unique)."""

    entries: tuple[KnowledgeEntry, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        object.__setattr__(self, "entries", tuple(self.entries))
        ids = [e.id for e in self.entries]
        duplicates = sorted({i for i in ids if ids.count(i) > 1})
        if duplicates:
            raise KnowledgeFormatError(f"entry ids must be unique; repeated: {', '.join(duplicates)}")

    @property
    def version(self) -> str:
        """``kb-`` + 12 hex digits of the sha256 of the entries' content (provenance excluded)."""
        blob = json.dumps([e.content() for e in self.entries], sort_keys=True).encode()
        return "kb-" + hashlib.sha256(blob).hexdigest()[:12]

    def entry(self, entry_id: str) -> KnowledgeEntry:
        for e in self.entries:
            if e.id == entry_id:
                return e
        raise KeyError(entry_id)

    def ids(self) -> tuple[str, ...]:
        return tuple(e.id for e in self.entries)

    def retrieve(self, scene, limit: int = 8):
        """The entries that apply to ``scene``, ranked (see :func:`parkmind.knowledge.retrieval.retrieve`)."""
        from parkmind.knowledge.retrieval import retrieve

        return retrieve(self, scene, limit)

    def __len__(self) -> int:
        return len(self.entries)


EMPTY = KnowledgeBase()
