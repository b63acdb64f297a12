"""Machine-readable knowledge tags the geometric decider honours.

A :class:`~parkmind.knowledge.base.KnowledgeEntry` lists operations in words; any of them may
contain tags ``key:value`` (anywhere in the text, e.g. ``"reverse in (final_mode:reverse)"``).
Tags in ``allowed`` are requirements, tags in ``forbidden`` are exclusions:

======================  ===============================  =====================================
tag                     in ``allowed``                   in ``forbidden``
======================  ===============================  =====================================
``final_mode:M``        the final segment drives in M    the final segment never drives in M
``first_mode:M``        the first segment drives in M    the first segment never drives in M
``max_segments:N``      at most N segments               (ignored)
``max_gear_changes:N``  at most N gear changes           (ignored)
``stage:far_side``      the last staging pose lies       it never lies beyond the goal
                        beyond the goal (seen from the
                        start)
``stage:near_side``     ... before the goal              it never lies before the goal
``stage:open_side``     ... in open space (footprint     it never lies in open space
                        clearance >= 0.5 m)
======================  ===============================  =====================================

``M`` is ``forward`` or ``reverse``; ``N`` a positive integer. Tags are read only from entries
that match the scene (:meth:`KnowledgeEntry.matches`). Free text, unknown keys and malformed
values are ignored and listed in :attr:`KnowledgeRules.ignored` (recorded in the proposal
notes). Contradictions (both final modes forbidden) leave the rule that would make planning
impossible out and say so.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from parkmind.decision.geometric.graph import Constraints
from parkmind.knowledge.base import KnowledgeEntry
from parkmind.scene.scene import Scene

TAG = re.compile(r"\b([a-z_]+):([a-z_0-9]+)\b")
MODES = {"forward": 1, "reverse": -1}
STAGES = ("far_side", "near_side", "open_side")
KNOWN = ("final_mode", "first_mode", "max_segments", "max_gear_changes", "stage")


@dataclass(frozen=True)
class KnowledgeRules:
    """The constraints read from the knowledge entries, and what was applied or ignored."""

    constraints: Constraints = field(default_factory=Constraints)
    applied: tuple[str, ...] = ()  # e.g. "K3: forbidden final_mode:forward"
    ignored: tuple[str, ...] = ()  # tags that could not be used, with the reason


def read_rules(entries: tuple[KnowledgeEntry, ...], scene: Scene) -> KnowledgeRules:
    """Collect the tags of the entries that match ``scene`` into :class:`Constraints`."""
    final, first = {1, -1}, {1, -1}
    max_seg: int | None = None
    max_changes: int | None = None
    stage: str | None = None
    stage_forbidden: set[str] = set()
    applied: list[str] = []
    ignored: list[str] = []
    for entry in entries:
        if not entry.matches(scene):
            continue
        for kind, texts in (("allowed", entry.allowed), ("forbidden", entry.forbidden)):
            for text in texts:
                for key, value in TAG.findall(str(text).lower()):
                    tag = f"{entry.id}: {kind} {key}:{value}"
                    if key not in KNOWN:
                        continue  # "e.g." and other words with a colon are free text
                    ok = True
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
                    elif key in ("max_segments", "max_gear_changes"):
                        if kind == "forbidden" or not value.isdigit() or int(value) < (1 if key == "max_segments" else 0):
                            ok = False
                        elif key == "max_segments":
                            max_seg = int(value) if max_seg is None else min(max_seg, int(value))
                        else:
                            max_changes = int(value) if max_changes is None else min(max_changes, int(value))
                    elif key == "stage":
                        if value not in STAGES:
                            ok = False
                        elif kind == "allowed":
                            stage = value
                        else:
                            stage_forbidden.add(value)
                    if ok:
                        applied.append(tag)
                    else:
                        ignored.append(f"{tag} (not understood)")
    constraints = Constraints(final_modes=frozenset(final), first_modes=frozenset(first), max_segments=max_seg,
                              max_gear_changes=max_changes, stage=stage, stage_forbidden=frozenset(stage_forbidden))
    return KnowledgeRules(constraints, tuple(applied), tuple(ignored))
