"""The failure dossier of the offline loop (paper §III-B): what went wrong, on which scene, with
which knowledge — the material a reviser works from.

A :class:`DossierItem` is made from one detailed run record (``RunTask(detail=True)``, see
:func:`parkmind.bench.tasks.attempt_summary`): the scene and its features, the knowledge version
and the entries that were retrieved, the run's status, every attempt's proposal (plan, rationales,
notes), solver diagnostics, validation errors and feedback, and the **observed patterns**
(:func:`patterns`) — short machine-readable labels of the failure that both revisers use:

========================  ======================================================================
pattern                   meaning
========================  ======================================================================
``no_plan``               the decider found no plan within its segment cap (some attempt)
``cap_reached``           a proposed plan used every segment the cap allows
``search_budget``         a decider search stopped on its budget (``budget`` in its notes)
``relaxed_guess``         a proposed plan's initial guesses cut through the scene
``final_failed:M``        the final segment (mode ``M``) failed to solve
``staging_failed:M``      an intermediate segment (mode ``M``) failed to solve
``collision``             a failed segment or the validator reported a collision or boundary hit
``terminal_missed``       a segment stopped outside its terminal region
``solver:S``              a segment stopped with solver status ``S`` (``max_iter``, ``solver_failed``)
``validation_failed``     every segment solved but the validator rejected the trajectory
``budget_exhausted``      the run ran out of its time budget
``sequence:SEQ``          a failed plan's gear sequence (``f``/``r`` letters)
========================  ======================================================================

Items are JSON (``to_dict``/``from_dict``) and are appended to ``dossier.jsonl`` in the evolve
folder; the outcome of every rejected candidate is appended as an item of kind ``verification``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from parkmind.knowledge.features import SceneFeatures

NOTE_WORDS = ("budget",)  # words in a decider search note that mean it ran out of budget


def _letters(plan: dict | None) -> str:
    if not plan:
        return ""
    return "".join("f" if s.get("mode") == "forward" else "r" for s in plan.get("segments", []))


def _cap(notes: str, default: int | None) -> int | None:
    """The segment cap of an attempt: raised by knowledge (``max_segments=N`` in its notes) or the default."""
    match = re.search(r"max_segments=(\d+)", notes)
    return int(match.group(1)) if match else default


def patterns(record: dict, max_segments: int | None = None) -> tuple[str, ...]:
    """The observed patterns of a detailed run record (see the module docstring), sorted."""
    out: set[str] = set()
    planning = record.get("planning") or {}
    if planning.get("status") == "budget_exhausted":
        out.add("budget_exhausted")
    for a in record.get("attempts_detail") or []:
        if a.get("success"):
            continue
        error = a.get("proposal_error") or ""
        notes = " ".join(a.get("proposal_notes") or [])
        if a.get("plan") is None and "no plan" in error:
            out.add("no_plan")
        if any(f": {w}," in notes or f": {w} " in notes for w in NOTE_WORDS):
            out.add("search_budget")
        if "do not keep the" in notes:
            out.add("relaxed_guess")
        seq = _letters(a.get("plan"))
        cap = _cap(notes, max_segments)
        if seq:
            out.add(f"sequence:{seq}")
            if cap is not None and len(seq) >= cap:
                out.add("cap_reached")
        ev = a.get("evidence") or {}
        if ev.get("stage") == "solve":
            i = ev.get("failed_segment")
            segs = (a.get("plan") or {}).get("segments") or []
            mode = segs[i]["mode"] if i is not None and i < len(segs) else "forward"
            final = i is not None and i == len(segs) - 1
            out.add(f"{'final' if final else 'staging'}_failed:{mode}")
            status = ev.get("segment_status")
            if status == "collision" or (ev.get("worst") or {}).get("kind") in ("obstacle", "boundary"):
                out.add("collision")
            elif status == "terminal_region_missed":
                out.add("terminal_missed")
            elif status in ("max_iter", "solver_failed"):
                out.add(f"solver:{status}")
        elif ev.get("stage") == "validate":
            out.add("validation_failed")
            if any(e.get("kind") in ("collision", "boundary") for e in ev.get("validation_errors") or []):
                out.add("collision")
    return tuple(sorted(out))


@dataclass(frozen=True)
class DossierItem:
    """One dossier record: a failed run (``kind = "failure"``) or the outcome of a rejected
    candidate (``kind = "verification"``, with ``candidate`` and ``reason``)."""

    id: str
    kind: str
    scene_id: str
    scene_spec: str
    family: str
    features: dict
    knowledge_version: str
    retrieved: tuple[dict, ...]
    status: str
    patterns: tuple[str, ...]
    attempts: tuple[dict, ...] = ()
    message: str = ""
    candidate: int | None = None
    reason: str = ""
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = dict(self.__dict__)
        d["retrieved"] = list(self.retrieved)
        d["patterns"] = list(self.patterns)
        d["attempts"] = list(self.attempts)
        return d

    @classmethod
    def from_dict(cls, data: dict) -> "DossierItem":
        known = set(cls.__dataclass_fields__)
        d = {k: v for k, v in data.items() if k in known}
        for key in ("retrieved", "patterns", "attempts"):
            d[key] = tuple(d.get(key) or ())
        return cls(**d)

    def excerpt(self) -> dict:
        """What the candidate log keeps of the item: no attempt details."""
        return {"id": self.id, "kind": self.kind, "scene": self.scene_id, "status": self.status,
                "patterns": list(self.patterns), "message": self.message[:500],
                "retrieved": [r.get("id") for r in self.retrieved]}


def item_from_record(item_id: str, record: dict, features: SceneFeatures, *, kind: str = "failure",
                     max_segments: int | None = None, candidate: int | None = None, reason: str = "") -> DossierItem:
    """A dossier item from a detailed run record."""
    planning = record.get("planning") or {}
    status = planning.get("status") or record.get("outcome") or "crashed"
    message = planning.get("message") or ((record.get("error") or {}).get("message") or "")
    return DossierItem(
        id=item_id, kind=kind, scene_id=record.get("scene_id", ""), scene_spec=(record.get("scene") or {}).get("spec", ""),
        family=str((record.get("scene") or {}).get("family") or ""),
        features=features.to_dict(), knowledge_version=record.get("knowledge_version", ""),
        retrieved=tuple(record.get("knowledge_retrieved") or ()), status=status,
        patterns=patterns(record, max_segments), attempts=tuple(record.get("attempts_detail") or ()),
        message=str(message), candidate=candidate, reason=reason,
    )


def sequences(item: DossierItem) -> tuple[str, ...]:
    """The gear sequences of the item's failed plans, in attempt order."""
    return tuple(p.split(":", 1)[1] for p in item.patterns if p.startswith("sequence:"))


def failed_final_modes(item: DossierItem) -> set[str]:
    return {p.split(":", 1)[1] for p in item.patterns if p.startswith("final_failed:")}


def as_text(item: DossierItem, limit: int = 6000) -> str:
    """The item in plain words (the knowledge-revision LLM's dossier excerpt)."""
    lines = [f"Scene {item.scene_id} ({item.status}): {item.message}"[:800],
             "Scene features: " + ", ".join(f"{k}={v}" for k, v in item.features.items()),
             "Observed patterns: " + (", ".join(item.patterns) or "none"),
             "Knowledge retrieved: " + (", ".join(str(r.get("id")) for r in item.retrieved) or "none")]
    for a in item.attempts:
        plan = a.get("plan") or {}
        segs = plan.get("segments") or []
        modes = "-".join("F" if s.get("mode") == "forward" else "R" for s in segs) or "no plan"
        lines.append(f"Attempt {int(a.get('index', 0)) + 1}: {a.get('status')} ({modes})")
        if a.get("proposal_error"):
            lines.append(f"  proposal: {a['proposal_error']}"[:600])
        for i, s in enumerate(segs):
            lines.append(f"  segment {i} {s.get('mode')}: {s.get('rationale', '')}"[:300])
        if a.get("feedback"):
            lines.append("  feedback: " + str(a["feedback"]).replace("\n", " ")[:1200])
    text = "\n".join(lines)
    return text[:limit]
