"""Retrieval by scene geometry: predicates first, text similarity as the tie-break, family a hint."""

from __future__ import annotations

import pytest

from parkmind.io import load_scene
from parkmind.knowledge import KnowledgeBase, KnowledgeEntry, Predicate, match, retrieve
from parkmind.knowledge.retrieval import retrieval_signature, similarity
from parkmind.scene.builtin import builtin_scene

TPCAP = "/work/shared/data/tpcap"


def _case(i):
    try:
        return load_scene(f"{TPCAP}/Case{i}.csv")
    except Exception as exc:  # the shared data may be absent on another machine
        pytest.skip(f"TPCAP case not available: {exc}")


PARALLEL = KnowledgeEntry("P", "tight parallel slot along a street", (Predicate("goal_kind", ("parallel_slot",)),
                                                                        Predicate("goal_longitudinal_free", high=3.0)),
                          ("shuffle (pocket_depth:9)",), family=("parallel",))
BAY = KnowledgeEntry("B", "perpendicular bay off an aisle", (Predicate("goal_kind", ("perpendicular_bay",)),),
                     ("final_mode:reverse",), family=("bay-reverse",))


def test_a_tpcap_case_without_family_retrieves_the_matching_entry_first():
    scene = _case(7)  # a parallel slot; its family is "tpcap"
    assert scene.family == "tpcap"
    kb = KnowledgeBase((BAY, PARALLEL))
    ranked = match(kb, scene)
    assert [r.id for r in ranked] == ["P", "B"] and ranked[0].applies and not ranked[1].applies
    assert ranked[0].score == 1.0 and ranked[1].score == 0.0
    assert any("goal_kind in {parallel_slot}" in m for m in ranked[0].matched)
    assert [r.id for r in retrieve(kb, scene)] == ["P"]


def test_family_is_a_hint_never_a_condition():
    scene = builtin_scene("garage-02")
    wrong_family = KnowledgeEntry("G", "garage", (Predicate("goal_kind", ("garage",)),), family=("parallel",))
    assert [r.id for r in retrieve(KnowledgeBase((wrong_family,)), scene)] == ["G"]


def test_more_specific_entries_rank_first_and_text_breaks_ties():
    scene = builtin_scene("bay-reverse-04")
    general = KnowledgeEntry("A", "anything", (Predicate("goal_enclosed_three_sides", (True,)),))
    specific = KnowledgeEntry("Z", "bay", (Predicate("goal_kind", ("perpendicular_bay",)),
                                           Predicate("goal_lateral_free", high=2.0)))
    worded = KnowledgeEntry("C", "a perpendicular bay entered through its front side", (Predicate("goal_kind", ("perpendicular_bay",)),))
    plain = KnowledgeEntry("D", "zzz", (Predicate("goal_kind", ("perpendicular_bay",)),))
    ranked = [r.id for r in retrieve(KnowledgeBase((general, plain, worded, specific)), scene)]
    assert ranked == ["Z", "C", "A", "D"]  # two predicates first; then words; then the id


def test_limit_and_empty_base():
    scene = builtin_scene("bay-reverse-01")
    many = KnowledgeBase(tuple(KnowledgeEntry(f"E{i}", "", (Predicate("goal_kind", ("perpendicular_bay",)),))
                               for i in range(12)))
    assert len(retrieve(many, scene, limit=5)) == 5 and len(retrieve(many, scene)) == 8
    assert retrieve(KnowledgeBase(), scene) == ()


def test_similarity_is_a_cosine_in_unit_range():
    assert similarity("parallel slot", "parallel slot") == pytest.approx(1.0)
    assert similarity("parallel slot", "garage door") == 0.0
    assert similarity("", "anything") == 0.0
    assert 0.0 < similarity("tight parallel slot", "a parallel street") < 1.0


def test_signature_changes_only_with_what_a_scene_retrieves():
    scene = builtin_scene("parallel-03")
    other = KnowledgeEntry("X", "garages", (Predicate("goal_kind", ("garage",)),), ("segment_cap:12",))
    base = KnowledgeBase((PARALLEL,))
    with_other = KnowledgeBase((PARALLEL, other))
    assert retrieval_signature(retrieve(base, scene)) == retrieval_signature(retrieve(with_other, scene))
    changed = KnowledgeBase((KnowledgeEntry("P", PARALLEL.scene_description, PARALLEL.when, ("pocket_depth:10",)),))
    assert retrieval_signature(retrieve(base, scene)) != retrieval_signature(retrieve(changed, scene))
