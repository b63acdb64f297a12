"""Knowledge-base files, written atomically, and the names users give on the command line.

A file is one JSON object::

    {"format": "parkmind-knowledge/2", "version": "kb-…", "entries": [{"id", "scene_description",
     "when": [predicates], "allowed": [...], "forbidden": [...], "family": [...],
     "provenance": {...} | null}, ...]}

``version`` is written for people; on reading it is recomputed from the content (so a
hand-edited file simply has a new version). Unknown keys, duplicate ids and malformed predicates are
:class:`~parkmind.errors.KnowledgeFormatError` naming the file and the field.

:func:`save_knowledge` writes to a temporary file in the same folder, flushes and fsyncs it and
renames it over the target (``os.replace`` is atomic on POSIX), so a reader — or a process
killed mid-write — sees the old file or the new one, never half of one.

Names (:func:`resolve_knowledge`): ``empty`` is the empty base (zero-shot), ``shipped`` (or no
name) the evolved base that ships with parkmind (:data:`SHIPPED_PATH`), anything else a file.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from parkmind.errors import KnowledgeFormatError, SceneFormatError
from parkmind.knowledge.base import EMPTY, KnowledgeBase, KnowledgeEntry

KNOWLEDGE_FORMAT = "parkmind-knowledge/2"
SHIPPED_PATH = Path(__file__).resolve().parent / "data" / "shipped.json"
NAMES = ("empty", "shipped")
TOP_KEYS = ("format", "version", "entries", "description")


def knowledge_from_dict(data: dict, *, source: str | None = None) -> KnowledgeBase:
    """A base from the parsed JSON object of a knowledge file."""
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise KnowledgeFormatError(f"unknown key(s) {unknown}; a knowledge file has {', '.join(TOP_KEYS)}",
                                   source=source)
    fmt = data.get("format", KNOWLEDGE_FORMAT)
    if fmt != KNOWLEDGE_FORMAT:
        raise KnowledgeFormatError(f"format {fmt!r} is not {KNOWLEDGE_FORMAT!r}", source=source, field="format")
    entries = data.get("entries")
    if not isinstance(entries, list):
        raise KnowledgeFormatError("must be an object with a list 'entries'", source=source, field="entries")
    out = []
    for i, e in enumerate(entries):
        try:
            out.append(KnowledgeEntry.from_dict(e))
        except KnowledgeFormatError as exc:
            raise KnowledgeFormatError(exc.detail, source=source, field=f"entries[{i}]") from None
    try:
        return KnowledgeBase(tuple(out))
    except KnowledgeFormatError as exc:
        raise KnowledgeFormatError(exc.detail, source=source, field="entries") from None


def knowledge_to_dict(kb: KnowledgeBase, description: str | None = None) -> dict:
    d = {"format": KNOWLEDGE_FORMAT, "version": kb.version}
    if description:
        d["description"] = description
    d["entries"] = [e.to_dict() for e in kb.entries]
    return d


def load_knowledge(path: str | Path) -> KnowledgeBase:
    """Read a knowledge-base file (errors name the file and the field)."""
    from parkmind.io.files import read_json_object

    data = read_json_object(path, kind="knowledge-base")
    return knowledge_from_dict(data, source=str(path))


def write_json_atomic(path: str | Path, data: dict | list) -> Path:
    """Write ``data`` as JSON to ``path`` atomically (temporary file, fsync, rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; a written file gets the usual permissions
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            json.dump(data, handle, indent=1)
            handle.write("\n")
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def save_knowledge(kb: KnowledgeBase, path: str | Path, description: str | None = None) -> Path:
    """Write ``kb`` to ``path`` atomically (see the module docstring)."""
    return write_json_atomic(path, knowledge_to_dict(kb, description))


def shipped_knowledge() -> KnowledgeBase:
    """The evolved base that ships with parkmind (the empty base if the file is absent)."""
    if not SHIPPED_PATH.exists():
        return EMPTY
    return load_knowledge(SHIPPED_PATH)


def resolve_knowledge(spec: str | Path | None) -> KnowledgeBase:
    """``None``/``"shipped"`` -> the shipped base, ``"empty"`` -> the empty base, else a file."""
    if spec is None or str(spec) == "shipped":
        return shipped_knowledge()
    if str(spec) == "empty":
        return EMPTY
    path = Path(spec)
    if not path.exists() and os.sep not in str(spec) and not str(spec).endswith(".json"):
        raise SceneFormatError(f"is neither a knowledge-base file nor one of {', '.join(NAMES)}; pass a .json file "
                               "written by `parkmind evolve` or `empty` for zero-shot", source=str(spec))
    return load_knowledge(path)


def knowledge_path(spec: str | Path | None) -> str | None:
    """The file behind a knowledge spec (None for the empty base)."""
    if spec is None or str(spec) == "shipped":
        return str(SHIPPED_PATH) if SHIPPED_PATH.exists() else None
    if str(spec) == "empty":
        return None
    return str(Path(spec).resolve())
