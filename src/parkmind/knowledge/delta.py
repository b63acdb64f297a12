"""Knowledge deltas: the one or two operations a reviser proposes (paper §III-B).

A delta is JSON (the reply format of the knowledge-revision LLM too)::

    {"rationale": "why", "operations": [
        {"op": "add", "entry": {entry}},
        {"op": "modify", "id": "K3", "entry": {the entry as it should read, same id}},
        {"op": "delete", "id": "K2"},
        {"op": "merge", "ids": ["K1", "K4"], "entry": {the merged entry}}]}

:func:`parse_delta` checks the structure and :func:`check_delta` the delta against the base it
revises; both raise :class:`~parkmind.errors.KnowledgeFormatError` with the reason, which the
offline loop records as a rejected candidate. Besides the format, a delta is **unsafe** (and
rejected) when it has more than :data:`MAX_OPERATIONS` operations, adds or rewrites an entry
without predicates (it would apply to every scene), or refers to ids that do not exist.
:func:`apply_delta` returns the revised base; entries keep their order, added ones go last, a
merged entry takes the place of the first merged id.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from parkmind import jsonio
from parkmind.errors import KnowledgeFormatError
from parkmind.knowledge.base import KnowledgeBase, KnowledgeEntry

MAX_OPERATIONS = 2  # [-] operations per delta (the paper: "a delta of one or two")
OPERATIONS = ("add", "modify", "delete", "merge")


@dataclass(frozen=True)
class Operation:
    """One operation: ``op`` with the ids it touches and the entry it writes (None for delete)."""

    op: str
    ids: tuple[str, ...] = ()
    entry: KnowledgeEntry | None = None

    def to_dict(self) -> dict:
        if self.op == "add":
            return {"op": "add", "entry": self.entry.content()}
        if self.op == "delete":
            return {"op": "delete", "id": self.ids[0]}
        if self.op == "modify":
            return {"op": "modify", "id": self.ids[0], "entry": self.entry.content()}
        return {"op": "merge", "ids": list(self.ids), "entry": self.entry.content()}

    def describe(self) -> str:
        if self.op == "add":
            return f"add {self.entry.id}"
        if self.op == "delete":
            return f"delete {self.ids[0]}"
        if self.op == "modify":
            return f"modify {self.ids[0]}"
        return f"merge {' + '.join(self.ids)} -> {self.entry.id}"


@dataclass(frozen=True)
class Delta:
    operations: tuple[Operation, ...]
    rationale: str = ""

    def to_dict(self) -> dict:
        return {"rationale": self.rationale, "operations": [o.to_dict() for o in self.operations]}

    def describe(self) -> str:
        return "; ".join(o.describe() for o in self.operations)

    def touched_ids(self) -> set[str]:
        ids = set()
        for o in self.operations:
            ids.update(o.ids)
            if o.entry is not None:
                ids.add(o.entry.id)
        return ids


def parse_delta(data: Any) -> Delta:
    """A :class:`Delta` from its JSON object (or text); KnowledgeFormatError says what is wrong."""
    if isinstance(data, str):
        try:
            data = jsonio.loads(data)
        except jsonio.JsonInputError as exc:
            why = f"{exc.msg} at line {exc.lineno}, column {exc.colno}" if exc.syntax else exc.detail
            raise KnowledgeFormatError(f"the delta is not JSON ({why})") from None
    if not isinstance(data, dict):
        raise KnowledgeFormatError("a delta must be an object with 'operations'")
    unknown = sorted(set(data) - {"rationale", "operations"})
    if unknown:
        raise KnowledgeFormatError(f"unknown delta key(s) {unknown}; a delta has 'rationale' and 'operations'")
    ops = data.get("operations")
    if not isinstance(ops, list) or not ops:
        raise KnowledgeFormatError("'operations' must be a non-empty list")
    if len(ops) > MAX_OPERATIONS:
        raise KnowledgeFormatError(f"unsafe: {len(ops)} operations; a delta has at most {MAX_OPERATIONS}")
    rationale = data.get("rationale", "")
    if not isinstance(rationale, str):
        raise KnowledgeFormatError("'rationale' must be a string")
    return Delta(tuple(_operation(o, i) for i, o in enumerate(ops)), rationale)


def _operation(data: Any, index: int) -> Operation:
    where = f"operations[{index}]"
    if not isinstance(data, dict) or data.get("op") not in OPERATIONS:
        raise KnowledgeFormatError(f"{where}: needs 'op', one of {', '.join(OPERATIONS)}")
    op = data["op"]
    allowed = {"add": {"op", "entry"}, "modify": {"op", "id", "entry"}, "delete": {"op", "id"},
               "merge": {"op", "ids", "entry"}}[op]
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise KnowledgeFormatError(f"{where}: unknown key(s) {unknown} for {op!r} (takes {', '.join(sorted(allowed))})")
    entry = None
    if "entry" in allowed:
        if "entry" not in data:
            raise KnowledgeFormatError(f"{where}: {op!r} needs an 'entry'")
        try:
            entry = KnowledgeEntry.from_dict({**data["entry"], "provenance": None}
                                             if isinstance(data["entry"], dict) else data["entry"])
        except KnowledgeFormatError as exc:
            raise KnowledgeFormatError(f"{where}.entry: {exc.detail}") from None
        if not entry.when:
            raise KnowledgeFormatError(f"unsafe: {where}.entry {entry.id!r} has no predicates in 'when', so it would "
                                       "apply to every scene")
    if op in ("modify", "delete"):
        if not isinstance(data.get("id"), str):
            raise KnowledgeFormatError(f"{where}: {op!r} needs the 'id' of an existing entry")
        ids = (data["id"],)
        if op == "modify" and entry.id != ids[0]:
            raise KnowledgeFormatError(f"{where}: a modified entry keeps its id ({ids[0]!r}, got {entry.id!r})")
    elif op == "merge":
        ids = data.get("ids")
        if not isinstance(ids, list) or len(ids) < 2 or not all(isinstance(i, str) for i in ids) \
                or len(set(ids)) != len(ids):
            raise KnowledgeFormatError(f"{where}: 'merge' needs 'ids', two or more different entry ids")
        ids = tuple(ids)
    else:
        ids = ()
    return Operation(op, ids, entry)


def check_delta(delta: Delta, knowledge: KnowledgeBase) -> None:
    """KnowledgeFormatError unless ``delta`` can be applied to ``knowledge``."""
    present = set(knowledge.ids())
    for i, o in enumerate(delta.operations):
        missing = [x for x in o.ids if x not in present]
        if missing:
            raise KnowledgeFormatError(f"operations[{i}] ({o.op}): no entry {', '.join(map(repr, missing))} in the base "
                                       f"(it has {', '.join(sorted(present)) or 'no entries'})")
        if o.op == "add" and o.entry.id in present:
            raise KnowledgeFormatError(f"operations[{i}] (add): entry id {o.entry.id!r} exists; use 'modify'")
        if o.op == "merge" and o.entry.id in present and o.entry.id not in o.ids:
            raise KnowledgeFormatError(f"operations[{i}] (merge): id {o.entry.id!r} belongs to another entry")
        present -= set(o.ids)
        if o.entry is not None:
            present.add(o.entry.id)


def apply_delta(knowledge: KnowledgeBase, delta: Delta) -> KnowledgeBase:
    """The base after ``delta`` (checked first; see the module docstring for the order)."""
    check_delta(delta, knowledge)
    entries = list(knowledge.entries)
    for o in delta.operations:
        ids = [e.id for e in entries]
        if o.op == "add":
            entries.append(o.entry)
        elif o.op == "delete":
            entries.pop(ids.index(o.ids[0]))
        elif o.op == "modify":
            entries[ids.index(o.ids[0])] = o.entry
        else:
            first = min(ids.index(x) for x in o.ids)
            kept = [e for e in entries if e.id not in o.ids]
            kept.insert(sum(1 for e in entries[:first] if e.id not in o.ids), o.entry)
            entries = kept
    return KnowledgeBase(tuple(entries))


def diff_bases(old: KnowledgeBase, new: KnowledgeBase) -> dict:
    """What changed from ``old`` to ``new``: ids ``added`` and ``removed``, and per ``changed``
    id the fields that differ (``{field: [old value, new value]}``; provenance ignored)."""
    before = {e.id: e.content() for e in old.entries}
    after = {e.id: e.content() for e in new.entries}
    changed = {}
    for entry_id in before.keys() & after.keys():
        fields = {k: [before[entry_id][k], after[entry_id][k]] for k in before[entry_id]
                  if before[entry_id][k] != after[entry_id][k]}
        if fields:
            changed[entry_id] = fields
    return {"old_version": old.version, "new_version": new.version,
            "added": [i for i in after if i not in before], "removed": [i for i in before if i not in after],
            "changed": dict(sorted(changed.items()))}
