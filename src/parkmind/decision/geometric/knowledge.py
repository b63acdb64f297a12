"""Machine-readable knowledge tags the geometric decider acts on.

A retrieved :class:`~parkmind.knowledge.base.KnowledgeEntry` lists operations in words; any of
them may contain tags ``key:value`` (anywhere in the text, e.g. ``"reverse in
(final_mode:reverse)"``). Tags in ``allowed`` are requirements or permissions, tags in
``forbidden`` exclusions. Each tag is one of the decider's strategic levers:

=========================  ======================================  ==================================
tag                        in ``allowed``                          in ``forbidden``
=========================  ======================================  ==================================
``final_mode:M``           the final segment drives in M           it never drives in M
``first_mode:M``           the first segment drives in M           it never drives in M
``modes:SEQ``              plans with exactly this gear sequence   never this gear sequence
                           are searched first (``SEQ`` of ``f``
                           and ``r``, e.g. ``modes:rfr``); the
                           free search only if none is found
``max_segments:N``         at most N segments                      (ignored)
``max_gear_changes:N``     at most N gear changes                  (ignored)
``segment_cap:N``          the segment cap rises to N (at most     (ignored)
                           :data:`~parkmind.plan.schema.MAX_SEGMENTS_EXTENDED`);
                           the multi-point-turn chains get longer
``stage:far_side``         the last staging pose lies beyond the   it never does
                           goal (seen from the start)
``stage:near_side``        ... before the goal                     it never does
``stage:open_side``        ... in open space (clearance >= 0.5 m)  it never does
``stage_box:X0,X1,Y0,Y1``  the last staging pose's reference       it never lies in that box
                           point lies in this box of the goal's
                           frame [m] (x along the goal heading,
                           y to its left)
``turn_search:N``          the goal's multi-point-turn search is   (ignored)
                           always extended; with N in 2..4 every
                           turn search also gets N times its
                           expansions
``pocket_depth:N``         shuffles out of a confined goal up to   (ignored)
                           N moves (N in 1..10)
=========================  ======================================  ==================================

``M`` is ``forward`` or ``reverse``; ``N`` a positive integer. The decider reads the tags of
exactly the entries it receives (retrieval has already decided which apply). Several entries
combine: caps that lower (``max_segments``) take the smallest value, caps that raise
(``segment_cap``, ``turn_search``, ``pocket_depth``) the largest. Free text, unknown keys and
malformed values are ignored and listed in :attr:`KnowledgeRules.ignored` (recorded in the
proposal notes); contradictions that would make planning impossible (both final modes
forbidden) are left out and said so. ``segment_cap``, ``turn_search`` and ``pocket_depth``
change what the decider precomputes for the scene (:attr:`KnowledgeRules.options`); the rest
shape the search (:attr:`KnowledgeRules.constraints`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from parkmind.decision.geometric.graph import Constraints
from parkmind.plan.schema import MAX_SEGMENTS_EXTENDED

NUMBER = r"-?\d+(?:\.\d+)?"
TAG = re.compile(rf"\b([a-z_]+):({NUMBER}(?:,{NUMBER})*|[a-z][a-z_0-9]*)")
MODES = {"forward": 1, "reverse": -1}
LETTERS = {"f": 1, "r": -1}
STAGES = ("far_side", "near_side", "open_side")
KNOWN = ("final_mode", "first_mode", "modes", "max_segments", "max_gear_changes", "segment_cap", "stage",
         "stage_box", "turn_search", "pocket_depth")
TURN_SEARCH_MAX = 4  # [-] largest multiplier of the multi-point-turn expansions
POCKET_DEPTH_MAX = 10  # [-] deepest pocket-shuffle search a tag may ask for


@dataclass(frozen=True)
class KnowledgeRules:
    """What the entries ask of the decider: search ``constraints``, option overrides for the
    scene model (``options``: ``max_segments``, ``maneuver_*``, ``pocket_depth``), and the tags
    that were ``applied`` or ``ignored`` (with the reason)."""

    constraints: Constraints = field(default_factory=Constraints)
    options: dict[str, Any] = field(default_factory=dict)
    applied: tuple[str, ...] = ()  # e.g. "K3: forbidden final_mode:forward"
    ignored: tuple[str, ...] = ()


def _entries(knowledge) -> list:
    """Entries from a retrieval result (objects with ``.entry``) or plain entries."""
    return [getattr(k, "entry", k) for k in knowledge]


def read_rules(knowledge, base_options=None) -> KnowledgeRules:
    """Collect the tags of the retrieved entries ``knowledge`` (see the module docstring).
    ``base_options`` (:class:`GeometricOptions`) is what ``turn_search`` multiplies."""
    final, first = {1, -1}, {1, -1}
    max_seg: int | None = None
    max_changes: int | None = None
    cap: int | None = None
    turn: int | None = None
    pocket: int | None = None
    stage: str | None = None
    stage_forbidden: set[str] = set()
    box: tuple[float, ...] | None = None
    boxes_forbidden: list[tuple[float, ...]] = []
    first_sequences: list[tuple[int, ...]] = []
    forbidden_sequences: set[tuple[int, ...]] = set()
    applied: list[str] = []
    ignored: list[str] = []
    for entry in _entries(knowledge):
        for kind, texts in (("allowed", entry.allowed), ("forbidden", entry.forbidden)):
            for text in texts:
                for key, value in TAG.findall(str(text).lower()):
                    tag = f"{entry.id}: {kind} {key}:{value}"
                    if key not in KNOWN:
                        continue  # "e.g." and other words with a colon are free text
                    ok = True
                    number = int(value) if value.isdigit() else None
                    if key in ("final_mode", "first_mode"):
                        if value not in MODES:
                            ok = False
                        else:
                            target = final if key == "final_mode" else first
                            gear = MODES[value]
                            keep = {gear} if kind == "allowed" else target - {gear}
                            if not (target & keep):
                                ignored.append(f"{tag} (contradicts an earlier rule; would forbid both modes)")
                                continue
                            target &= keep
                    elif key == "modes":
                        if not value or set(value) - set(LETTERS) or len(value) > MAX_SEGMENTS_EXTENDED:
                            ok = False
                        else:
                            seq = tuple(LETTERS[c] for c in value)
                            if kind == "allowed":
                                if seq not in first_sequences:
                                    first_sequences.append(seq)
                            else:
                                forbidden_sequences.add(seq)
                    elif key in ("max_segments", "max_gear_changes", "segment_cap", "turn_search", "pocket_depth"):
                        lowest = 0 if key == "max_gear_changes" else 1
                        highest = {"segment_cap": MAX_SEGMENTS_EXTENDED, "turn_search": TURN_SEARCH_MAX,
                                   "pocket_depth": POCKET_DEPTH_MAX, "max_segments": MAX_SEGMENTS_EXTENDED}.get(key)
                        if kind == "forbidden" or number is None or number < lowest or (highest and number > highest):
                            ok = False
                        elif key == "max_segments":
                            max_seg = number if max_seg is None else min(max_seg, number)
                        elif key == "max_gear_changes":
                            max_changes = number if max_changes is None else min(max_changes, number)
                        elif key == "segment_cap":
                            cap = number if cap is None else max(cap, number)
                        elif key == "turn_search":
                            turn = number if turn is None else max(turn, number)
                        else:
                            pocket = number if pocket is None else max(pocket, number)
                    elif key == "stage":
                        if value not in STAGES:
                            ok = False
                        elif kind == "allowed":
                            stage = value
                        else:
                            stage_forbidden.add(value)
                    elif key == "stage_box":
                        parts = value.split(",")
                        try:
                            numbers = tuple(float(p) for p in parts)
                        except ValueError:
                            numbers = ()
                        if len(numbers) != 4 or numbers[0] >= numbers[1] or numbers[2] >= numbers[3]:
                            ok = False
                        elif kind == "allowed":
                            box = numbers
                        else:
                            boxes_forbidden.append(numbers)
                    if ok:
                        applied.append(tag)
                    else:
                        ignored.append(f"{tag} (not understood)")
    options: dict[str, Any] = {}
    if cap is not None:
        options["max_segments"] = cap
    if turn is not None:
        options["maneuver_escalate_always"] = True
        if turn > 1 and base_options is not None:
            options.update(maneuver_budget=base_options.maneuver_budget * turn,
                           maneuver_extend=base_options.maneuver_extend * turn,
                           maneuver_goal_extend=base_options.maneuver_goal_extend * turn)
    if pocket is not None:
        options["pocket_depth"] = pocket
    first_sequences = [s for s in first_sequences if s not in forbidden_sequences]
    constraints = Constraints(final_modes=frozenset(final), first_modes=frozenset(first), max_segments=max_seg,
                              max_gear_changes=max_changes, stage=stage, stage_forbidden=frozenset(stage_forbidden),
                              stage_box=box, stage_boxes_forbidden=tuple(boxes_forbidden),
                              sequences_first=tuple(first_sequences),
                              sequences_forbidden=frozenset(forbidden_sequences))
    return KnowledgeRules(constraints, options, tuple(applied), tuple(ignored))
