"""The ``geometric`` reviser: deterministic knowledge revision from failure evidence.

For a failed scene it lists candidate deltas, most specific first, and proposes the first one
not tried yet for that scene (:meth:`GeometricReviser.candidates`). Each candidate is one
lever of the embedded decider (the tags of :mod:`parkmind.decision.geometric.knowledge`) for
scenes like the failed one:

1. **widen** — an entry that already carries the lever the failure calls for, for the same
   goal kind, but misses this scene only on its tightness bounds: ``modify`` it so that its
   bounds include this scene (two such entries with the same lever: ``merge`` them);
2. **a fuller turn search, more segments** when the decider found no plan within its cap, used
   every segment of it, ran out of search budget or could only propose guesses that cut through
   the scene: first, if plans were found, the goal's multi-point-turn search in full
   (``turn_search:1``); then ``segment_cap:N`` with ``N = max_segments + 2`` (``turn_search:1``)
   and :data:`~parkmind.plan.schema.MAX_SEGMENTS_EXTENDED` (``turn_search:2``);
3. **switch the final entry mode** (``final_mode:M`` forbidden) when the final segment failed
   in mode ``M`` and never in the other one;
4. **never the failed gear sequence first** (``modes:SEQ`` forbidden) when the first attempt's
   sequence failed;
5. **stage in open space** (``stage:open_side``) when an intermediate segment collided;
6. **deeper pocket shuffles** (``pocket_depth:9``) for parallel slots;
7. **narrow or delete** an entry that was retrieved for this scene (it may be what misleads
   the decider here): ``modify`` it with a bound that excludes this scene, or ``delete`` it.

Where an entry applies is derived from the failed scene's features (:mod:`parkmind.knowledge.features`):
its goal kind, plus *tightness* bounds that hold for this scene and every tighter one of the
kind — ``goal_lateral_free <= v + 0.15 m`` (bays, slots, garages, corridors),
``goal_longitudinal_free <= v + 0.20 m`` (parallel slots), ``corridor_width <= w + 0.5 m`` and,
for turn-arounds, ``heading_change >= h - 30 deg``. Tighter scenes need at least the same
effort, so an entry learnt on one scene transfers to the tighter ones and to none that are
easier; verification on every previously solved scene it reaches is the safety net.
"""

from __future__ import annotations

import re
from dataclasses import replace

from parkmind.evolve.dossier import DossierItem, failed_final_modes, sequences
from parkmind.evolve.revisers.base import KnowledgeReviser, Revision, RevisionRequest
from parkmind.knowledge.base import KnowledgeBase, KnowledgeEntry
from parkmind.knowledge.delta import Delta, Operation
from parkmind.knowledge.predicates import Predicate
from parkmind.plan.schema import MAX_SEGMENTS_EXTENDED

LATERAL_SLACK = 0.15  # [m] a bound on goal_lateral_free sits this far above the failed scene's value
LONGITUDINAL_SLACK = 0.20  # [m] ... goal_longitudinal_free
CORRIDOR_SLACK = 0.5  # [m] ... corridor_width
HEADING_SLACK = 30.0  # [deg] ... heading_change (a lower bound, for turn-arounds)
TURN_AROUND = 120.0  # [deg] heading changes from this on count as turn-arounds
POCKET_DEPTH = 9  # [-] pocket-shuffle depth asked for parallel slots
SEARCH_PATTERNS = ("no_plan", "cap_reached", "search_budget", "relaxed_guess")
ENTRY_ID = re.compile(r"^K(\d+)$")


def _r(value: float) -> float:
    return round(float(value), 2) + 0.0


def applicability(features: dict) -> tuple[Predicate, ...]:
    """The predicates of a new entry learnt on a scene with these features (module docstring)."""
    kind = features["goal_kind"]
    preds = [Predicate("goal_kind", (kind,))]
    if kind in ("perpendicular_bay", "angled_slot", "garage", "corridor"):
        preds.append(Predicate("goal_lateral_free", high=_r(features["goal_lateral_free"] + LATERAL_SLACK)))
    if kind == "parallel_slot":
        preds.append(Predicate("goal_longitudinal_free", high=_r(features["goal_longitudinal_free"] + LONGITUDINAL_SLACK)))
    if kind != "open":
        preds.append(Predicate("corridor_width", high=_r(features["corridor_width"] + CORRIDOR_SLACK)))
    if features["heading_change"] >= TURN_AROUND:
        preds.append(Predicate("heading_change", low=_r(features["heading_change"] - HEADING_SLACK)))
    if kind == "open":
        preds.append(Predicate("start_kind", (features["start_kind"],)))
    return tuple(preds)


def _widened(entry: KnowledgeEntry, features: dict) -> KnowledgeEntry | None:
    """``entry`` with its bounds widened to cover a scene with ``features``, or None when a
    non-bound predicate (kind, membership) fails there."""
    new = []
    changed = False
    for p in entry.when:
        value = features[p.feature]
        if p.values:
            if value not in p.values:
                return None
            new.append(p)
            continue
        low, high = p.low, p.high
        if p.feature == "goal_lateral_free":
            slack = LATERAL_SLACK
        elif p.feature == "goal_longitudinal_free":
            slack = LONGITUDINAL_SLACK
        elif p.feature == "corridor_width":
            slack = CORRIDOR_SLACK
        elif p.feature == "heading_change":
            slack = HEADING_SLACK
        else:
            slack = 0.0
        if high is not None and value > high:
            high, changed = _r(value + slack), True
        if low is not None and value < low:
            low, changed = _r(value - slack), True
        new.append(Predicate(p.feature, (), low, high))
    return replace(entry, when=tuple(new), provenance=None) if changed else None


def _excluding(entry: KnowledgeEntry, features: dict) -> KnowledgeEntry | None:
    """``entry`` narrowed so that it no longer applies to a scene with ``features`` (its first
    upper bound lowered just below the scene's value), or None if it has no upper bound."""
    for i, p in enumerate(entry.when):
        if p.high is not None and p.feature in features:
            value = float(features[p.feature])
            high = _r(value - 0.01)
            if p.low is not None and high < p.low:
                return None
            when = list(entry.when)
            when[i] = Predicate(p.feature, (), p.low, high)
            return replace(entry, when=tuple(when), provenance=None)
    return None


def _tags(entry: KnowledgeEntry) -> tuple[tuple[str, ...], tuple[str, ...]]:
    tag = re.compile(r"\b[a-z_]+:[-a-z_0-9.,]+")
    return (tuple(sorted(t for text in entry.allowed for t in tag.findall(text.lower()))),
            tuple(sorted(t for text in entry.forbidden for t in tag.findall(text.lower()))))


class GeometricReviser(KnowledgeReviser):
    """Deterministic revision from the dossier's patterns and the scene features (see the
    module docstring)."""

    name = "geometric"
    deterministic = True

    def revise(self, request: RevisionRequest) -> Revision:
        tried = {_delta_key(e.get("delta")) for e in request.earlier if e.get("delta")}
        for label, delta in self.candidates(request.trigger, request.knowledge, request.max_segments):
            if _delta_key(delta.to_dict()) not in tried:
                return Revision(delta, raw=f"geometric reviser: {label}")
        return Revision(None, error="the geometric reviser has no further candidate for this failure", exhausted=True)

    # -- the candidate list ------------------------------------------------------------------------
    def candidates(self, item: DossierItem, knowledge: KnowledgeBase, max_segments: int) -> list[tuple[str, Delta]]:
        """Every candidate delta for the failure ``item``, in the order they are proposed."""
        features = item.features
        levers = self._levers(item, max_segments)
        out: list[tuple[str, Delta]] = []
        retrieved = {r.get("id") for r in item.retrieved}
        # 1. widen (or merge) existing entries that carry the same lever for this goal kind
        for label, allowed, forbidden, _ in levers:
            same = [e for e in knowledge.entries if e.id not in retrieved and _tags(e) == _tag_sets(allowed, forbidden)]
            wide = [(e, w) for e in same for w in [_widened(e, features)] if w is not None]
            if len(wide) >= 2:
                (a, wa), (b, wb) = wide[:2]
                merged = _merge(wa, wb)
                out.append((f"merge {a.id} and {b.id} widened to {item.scene_id}",
                            Delta((Operation("merge", (a.id, b.id), merged),),
                                  f"{a.id} and {b.id} carry the same lever ({label}); merged and widened to cover "
                                  f"{item.scene_id}")))
            for e, w in wide[:1]:
                out.append((f"widen {e.id} to {item.scene_id}",
                            Delta((Operation("modify", (e.id,), w),),
                                  f"{e.id} ({label}) misses {item.scene_id} only on its bounds; widened")))
        # 2.-6. a new entry per lever
        next_id = _next_id(knowledge)
        when = applicability(features)
        for label, allowed, forbidden, why in levers:
            entry = KnowledgeEntry(
                id=f"K{next_id}",
                scene_description=_description(features, why, item.scene_id),
                when=when, allowed=allowed, forbidden=forbidden,
                family=() if item.family in ("", "custom") else (item.family,))
            out.append((f"add {label}", Delta((Operation("add", (), entry),), f"{why} ({label})")))
        # 7. narrow or delete a retrieved entry
        for rid in sorted(i for i in retrieved if i in knowledge.ids()):
            entry = knowledge.entry(rid)
            narrowed = _excluding(entry, features)
            if narrowed is not None:
                out.append((f"narrow {rid} to exclude {item.scene_id}",
                            Delta((Operation("modify", (rid,), narrowed),),
                                  f"{rid} applied to {item.scene_id}, which still failed; narrowed")))
            out.append((f"delete {rid}", Delta((Operation("delete", (rid,)),),
                                               f"{rid} applied to {item.scene_id}, which still failed; deleted")))
        return out

    def _levers(self, item: DossierItem, max_segments: int) -> list[tuple[str, tuple[str, ...], tuple[str, ...], str]]:
        """(label, allowed, forbidden, why) per lever the item's patterns call for, in order."""
        pats = set(item.patterns)
        features = item.features
        out = []
        if pats & set(SEARCH_PATTERNS):
            why = _search_why(pats, max_segments)
            longer = [cap for cap in dict.fromkeys((min(MAX_SEGMENTS_EXTENDED, max_segments + 2), MAX_SEGMENTS_EXTENDED))
                      if cap > max_segments]
            if not pats & {"no_plan", "cap_reached"}:  # plans exist but cut through the scene: search turns first
                out.append(("extended turn search", ("search multi-point turns out of the goal in full "
                                                     "(turn_search:1)",), (), why))
            for k, cap in enumerate(longer):
                effort = 1 if k == 0 else 2
                out.append((f"segment cap {cap}, turn search x{effort}",
                            (f"plan up to {cap} segments with a deeper multi-point-turn search "
                             f"(segment_cap:{cap}, turn_search:{effort})",), (), why))
        finals = failed_final_modes(item)
        if len(finals) == 1:
            mode = next(iter(finals))
            other = "reverse" if mode == "forward" else "forward"
            out.append((f"final entry {other}", (f"enter the goal in {other}",),
                        (f"do not make the final entry in {mode} (final_mode:{mode})",),
                        f"the final {mode} entry failed"))
        seqs = sequences(item)
        if seqs:
            out.append((f"not {seqs[0].upper()}", (),
                        (f"do not start from the gear sequence {seqs[0].upper()} (modes:{seqs[0]})",),
                        f"the gear sequence {seqs[0].upper()} failed"))
        if any(p.startswith("staging_failed") for p in pats) and "collision" in pats:
            out.append(("stage in open space", ("stage the last reorientation in open space (stage:open_side)",), (),
                        "a staging segment collided"))
        if features["goal_kind"] == "parallel_slot":
            out.append(("deeper pocket shuffles", (f"shuffle out of the slot up to {POCKET_DEPTH} moves "
                                                   f"(pocket_depth:{POCKET_DEPTH})",), (),
                        "the slot needs more shuffles than the default search tries"))
        return out


def _search_why(pats: set[str], max_segments: int) -> str:
    if "no_plan" in pats:
        return f"no plan of at most {max_segments} segments was found"
    if "cap_reached" in pats:
        return f"the plans used all {max_segments} segments and failed"
    if "search_budget" in pats:
        return "the decider's search ran out of budget"
    return "the proposed guesses cut through the scene"


def _tag_sets(allowed, forbidden) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return _tags(KnowledgeEntry(id="x", allowed=tuple(allowed), forbidden=tuple(forbidden)))


def _merge(a: KnowledgeEntry, b: KnowledgeEntry) -> KnowledgeEntry:
    """One entry with the union of two entries' bounds (same membership predicates expected)."""
    by_feature = {p.feature: p for p in a.when}
    when = []
    for p in b.when:
        q = by_feature.pop(p.feature, None)
        if q is None:
            continue  # only in b: dropping it widens the merged entry
        if p.values or q.values:
            when.append(Predicate(p.feature, tuple(dict.fromkeys((*q.values, *p.values)))))
        else:
            low = None if p.low is None or q.low is None else min(p.low, q.low)
            high = None if p.high is None or q.high is None else max(p.high, q.high)
            if low is not None or high is not None:
                when.append(Predicate(p.feature, (), low, high))
    return replace(a, when=tuple(when), family=tuple(dict.fromkeys((*a.family, *b.family))),
                   scene_description=a.scene_description, provenance=None)


def _next_id(knowledge: KnowledgeBase) -> int:
    numbers = [int(m.group(1)) for e in knowledge.entries for m in [ENTRY_ID.match(e.id)] if m]
    return max(numbers, default=0) + 1


def _description(features: dict, why: str, scene: str) -> str:
    kind = features["goal_kind"].replace("_", " ")
    return (f"{kind} goal with {features['goal_lateral_free']:.2f} m lateral and "
            f"{features['goal_longitudinal_free']:.2f} m longitudinal free space, entered from its "
            f"{features['goal_entry_side']} side through a {features['corridor_width']:.1f} m corridor, heading change "
            f"{features['heading_change']:.0f} deg; learnt where {why} ({scene})")


def _delta_key(delta: dict | None) -> str:
    """What a delta does, without its words: two deltas that differ only in an entry's
    ``scene_description`` (which quotes the dossier's latest patterns) are the same candidate."""
    import json

    operations = [dict(op, entry={k: v for k, v in op["entry"].items() if k != "scene_description"})
                  if isinstance(op.get("entry"), dict) else op
                  for op in (delta.get("operations") or [] if delta else [])]
    return json.dumps(operations, sort_keys=True)
