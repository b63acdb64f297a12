"""Knowledge-base files and retrieval."""

from __future__ import annotations

import pytest

from parkmind.errors import SceneFormatError
from parkmind.knowledge import EMPTY, KnowledgeBase, KnowledgeEntry
from parkmind.knowledge.store import load_knowledge, save_knowledge
from parkmind.scene.builtin import builtin_scene


def test_round_trip_version_and_retrieval(tmp_path):
    kb = KnowledgeBase((
        KnowledgeEntry("bay", "reverse perpendicular bays", ("bay-reverse",), ("final_mode:reverse",), ("final_mode:forward",)),
        KnowledgeEntry("any", "every scene", ("*",), ("stage in the open aisle",)),
    ))
    path = save_knowledge(kb, tmp_path / "kb.json")
    back = load_knowledge(path)
    assert back == kb and back.version == kb.version != EMPTY.version
    assert [e.id for e in back.retrieve(builtin_scene("bay-reverse-01"))] == ["bay", "any"]
    assert [e.id for e in back.retrieve(builtin_scene("parallel-01"))] == ["any"]


@pytest.mark.parametrize("content, fragment", [
    ("{", "malformed JSON at line 1"),
    ("[]", "must hold a JSON object"),
    ('{"entries": 3}', "entries"),
    ('{"entries": [{"scene_description": "x"}]}', "entries[0]"),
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
