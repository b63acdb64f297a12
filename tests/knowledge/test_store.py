"""Knowledge-base files: round trip, strict reading, atomic writes, names."""

from __future__ import annotations

import json

import pytest

from parkmind.errors import KnowledgeFormatError, SceneFormatError
from parkmind.knowledge import EMPTY, KnowledgeBase, KnowledgeEntry, Predicate, Provenance
from parkmind.knowledge.store import (
    KNOWLEDGE_FORMAT,
    load_knowledge,
    resolve_knowledge,
    save_knowledge,
    shipped_knowledge,
)

BAY = KnowledgeEntry("K1", "reverse into tight perpendicular bays",
                     (Predicate("goal_kind", ("perpendicular_bay",)), Predicate("goal_lateral_free", high=1.2)),
                     ("reverse in (final_mode:reverse)",), ("final_mode:forward",), ("bay-reverse",),
                     Provenance("bay-reverse-04", "D0001", "kb-abc", 1, "add", "geometric", 0, "2026-12-21T00:00:00+00:00"))


def test_round_trip_keeps_content_version_and_provenance(tmp_path):
    kb = KnowledgeBase((BAY,))
    path = save_knowledge(kb, tmp_path / "kb.json")
    data = json.loads(path.read_text())
    assert data["format"] == KNOWLEDGE_FORMAT and data["version"] == kb.version
    back = load_knowledge(path)
    assert back == kb and back.version == kb.version != EMPTY.version
    assert back.entries[0].provenance.trigger_scene == "bay-reverse-04"


def test_version_ignores_provenance_but_not_content():
    a = KnowledgeBase((BAY,))
    b = KnowledgeBase((BAY.with_provenance(None),))
    c = KnowledgeBase((KnowledgeEntry("K1", BAY.scene_description, BAY.when, BAY.allowed, (), BAY.family),))
    assert a.version == b.version != c.version


@pytest.mark.parametrize("content, fragment", [
    ("{", "malformed JSON at line 1"),
    ("[]", "must hold a JSON object"),
    ('{"entries": 3}', "entries"),
    ('{"entries": [{"scene_description": "x"}]}', "entries[0]"),
    ('{"entries": [{"id": "a", "applies_to": ["bay"]}]}', "no longer read"),
    ('{"entries": [{"id": "a", "colour": "red"}]}', "unknown entry key"),
    ('{"entries": [{"id": "a", "when": [{"feature": "goal_colour", "in": ["red"]}]}]}', "unknown feature"),
    ('{"entries": [{"id": "a"}, {"id": "a"}]}', "unique"),
    ('{"format": "parkmind-knowledge/1", "entries": []}', "format"),
    ('{"entries": [], "extra": 1}', "unknown key"),
])
def test_malformed_files_name_the_problem(tmp_path, content, fragment):
    path = tmp_path / "kb.json"
    path.write_text(content)
    with pytest.raises(SceneFormatError) as err:
        load_knowledge(path)
    assert fragment in str(err.value) and "kb.json" in str(err.value)


def test_missing_file(tmp_path):
    with pytest.raises(SceneFormatError, match="no such file"):
        load_knowledge(tmp_path / "nope.json")


def test_atomic_write_leaves_no_partial_file(tmp_path, monkeypatch):
    path = save_knowledge(KnowledgeBase((BAY,)), tmp_path / "kb.json")
    before = path.read_text()

    def broken_dump(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(json, "dump", broken_dump)
    with pytest.raises(RuntimeError):
        save_knowledge(EMPTY, path)
    assert path.read_text() == before  # the old file is intact
    assert [p.name for p in tmp_path.iterdir()] == ["kb.json"]  # no temporary file left behind


def test_names_resolve(tmp_path):
    assert resolve_knowledge("empty") is EMPTY
    assert resolve_knowledge("shipped").version == shipped_knowledge().version == resolve_knowledge(None).version
    path = save_knowledge(KnowledgeBase((BAY,)), tmp_path / "kb.json")
    assert resolve_knowledge(str(path)).version == KnowledgeBase((BAY,)).version
    with pytest.raises(SceneFormatError, match="empty"):
        resolve_knowledge("nonsense")


def test_entries_are_checked_on_construction():
    with pytest.raises(KnowledgeFormatError, match="non-empty string"):
        KnowledgeEntry("")
    with pytest.raises(KnowledgeFormatError, match="list of strings"):
        KnowledgeEntry("a", allowed="final_mode:reverse")
    with pytest.raises(KnowledgeFormatError, match="Predicate"):
        KnowledgeEntry("a", when=({"feature": "goal_kind"},))
