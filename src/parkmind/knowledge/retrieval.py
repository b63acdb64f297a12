"""Retrieval: which knowledge entries apply to a scene, and why.

Every entry is scored against the scene's :func:`~parkmind.knowledge.features.scene_features`:

* ``score``: the fraction of its predicates that hold (an entry without predicates scores 1);
  an entry **applies** only when all of them hold (score 1);
* ``similarity``: cosine similarity in ``[0, 1]`` between the words of its
  ``scene_description`` and those of the scene (its description and the features' summary),
  the tie-break among entries that apply;
* ``family_hint``: the scene's family is one of the entry's ``family`` hints (a second
  tie-break, :data:`FAMILY_BONUS` added to the similarity; never a condition).

Ranking: score, then the number of predicates (the more specific entry first), then
similarity (+ family bonus), then id. :func:`retrieve` returns the top ``limit`` entries that
apply — exactly what the decider receives (the LLM prompt shows the matched predicates, the
geometric decider reads the tags) — and :func:`match` every entry, applicable or not, for
``parkmind kb match``.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass

from parkmind.knowledge.base import KnowledgeBase, KnowledgeEntry
from parkmind.knowledge.features import SceneFeatures, scene_features
from parkmind.scene.scene import Scene

FAMILY_BONUS = 0.25  # [-] added to the similarity when the scene's family is one of the entry's hints
DEFAULT_LIMIT = 8  # [-] entries handed to a decider at most
STOPWORDS = frozenset("a an the of in on at to and or is are with for from its it by be this that into as".split())
WORD = re.compile(r"[a-z][a-z0-9]+")


@dataclass(frozen=True)
class Retrieved:
    """One entry scored against one scene (see the module docstring)."""

    entry: KnowledgeEntry
    score: float
    similarity: float
    family_hint: bool
    matched: tuple[str, ...]  # the predicates that hold, with the scene's values
    failed: tuple[str, ...]  # the predicates that do not

    @property
    def applies(self) -> bool:
        return not self.failed

    @property
    def id(self) -> str:
        return self.entry.id

    def rank_key(self) -> tuple:
        return (-self.score, -len(self.entry.when), -(self.similarity + FAMILY_BONUS * self.family_hint), self.entry.id)

    def to_dict(self) -> dict:
        return {"id": self.entry.id, "applies": self.applies, "score": round(self.score, 4),
                "similarity": round(self.similarity, 4), "family_hint": self.family_hint,
                "matched": list(self.matched), "failed": list(self.failed)}


def _words(text: str) -> Counter:
    return Counter(w for w in WORD.findall(text.lower().replace("_", " ")) if w not in STOPWORDS)


def similarity(a: str, b: str) -> float:
    """Cosine similarity of the word counts of two texts (0 when either has no words)."""
    wa, wb = _words(a), _words(b)
    if not wa or not wb:
        return 0.0
    dot = sum(wa[w] * wb[w] for w in wa.keys() & wb.keys())
    return dot / math.sqrt(sum(v * v for v in wa.values()) * sum(v * v for v in wb.values()))


def scene_text(scene: Scene, features: SceneFeatures | None = None) -> str:
    """The words a scene is compared with: its description and its features' summary."""
    features = features or scene_features(scene)
    return f"{scene.description} {features.summary()}"


def score_entry(entry: KnowledgeEntry, scene: Scene, features: SceneFeatures | None = None,
                text: str | None = None) -> Retrieved:
    features = features or scene_features(scene)
    matched, failed = [], []
    for predicate in entry.when:
        (matched if predicate.holds(features) else failed).append(predicate.describe(features))
    score = 1.0 if not entry.when else len(matched) / len(entry.when)
    text = scene_text(scene, features) if text is None else text
    return Retrieved(entry, score, similarity(entry.scene_description, text), scene.family in entry.family,
                     tuple(matched), tuple(failed))


def match(knowledge: KnowledgeBase, scene: Scene) -> tuple[Retrieved, ...]:
    """Every entry of ``knowledge`` scored against ``scene``, best first."""
    features = scene_features(scene)
    text = scene_text(scene, features)
    return tuple(sorted((score_entry(e, scene, features, text) for e in knowledge.entries), key=Retrieved.rank_key))


def retrieve(knowledge: KnowledgeBase, scene: Scene, limit: int = DEFAULT_LIMIT) -> tuple[Retrieved, ...]:
    """The top ``limit`` entries of ``knowledge`` that apply to ``scene``, best first."""
    if not knowledge.entries:
        return ()
    return tuple(r for r in match(knowledge, scene) if r.applies)[:limit]


def retrieval_signature(retrieved: tuple[Retrieved, ...]) -> tuple:
    """What a deterministic decider sees of the retrieval: the entries' content, in order.
    Two bases with equal signatures on a scene give a deterministic decider the same input there."""
    return tuple((r.entry.id, repr(sorted(r.entry.content().items())), r.matched) for r in retrieved)
