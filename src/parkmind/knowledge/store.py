"""Knowledge-base files: JSON ``{"entries": [{"id", "scene_description", "applies_to", "allowed",
"forbidden"}]}``."""

from __future__ import annotations

import json
from pathlib import Path

from parkmind.errors import SceneFormatError
from parkmind.knowledge.base import KnowledgeBase, KnowledgeEntry


def load_knowledge(path: str | Path) -> KnowledgeBase:
    from parkmind.io.reader import read_json_object

    data = read_json_object(path, kind="knowledge-base")
    entries = data.get("entries") if isinstance(data, dict) else None
    if not isinstance(entries, list):
        raise SceneFormatError("must be an object with a list 'entries'", source=str(path), field="entries")
    out = []
    for i, e in enumerate(entries):
        if not isinstance(e, dict) or "id" not in e:
            raise SceneFormatError("each entry needs an object with an 'id'", source=str(path), field=f"entries[{i}]")
        out.append(KnowledgeEntry.from_dict(e))
    return KnowledgeBase(tuple(out))


def save_knowledge(kb: KnowledgeBase, path: str | Path) -> Path:
    path = Path(path)
    path.write_text(json.dumps({"version": kb.version, "entries": [e.to_dict() for e in kb.entries]}, indent=1) + "\n")
    return path
