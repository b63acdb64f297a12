"""Knowledge deltas: parsing, safety checks, application, diffs."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from parkmind.errors import KnowledgeFormatError
from parkmind.knowledge import KnowledgeBase, KnowledgeEntry
from parkmind.knowledge.delta import apply_delta, diff_bases, parse_delta

WHEN = [{"feature": "goal_kind", "in": ["garage"]}]


def _entry(i, allowed=("segment_cap:10",)):
    return {"id": i, "scene_description": f"entry {i}", "when": WHEN, "allowed": list(allowed)}


BASE = KnowledgeBase(tuple(KnowledgeEntry.from_dict(_entry(i)) for i in ("K1", "K2", "K3")))


def test_add_modify_delete_merge():
    kb = apply_delta(BASE, parse_delta({"operations": [{"op": "add", "entry": _entry("K4")}]}))
    assert kb.ids() == ("K1", "K2", "K3", "K4")
    kb = apply_delta(BASE, parse_delta({"operations": [{"op": "modify", "id": "K2", "entry": _entry("K2", ("x:y",))}]}))
    assert kb.entry("K2").allowed == ("x:y",) and kb.ids() == BASE.ids()
    kb = apply_delta(BASE, parse_delta({"operations": [{"op": "delete", "id": "K1"}]}))
    assert kb.ids() == ("K2", "K3")
    kb = apply_delta(BASE, parse_delta({"operations": [{"op": "merge", "ids": ["K2", "K3"], "entry": _entry("K5")}]}))
    assert kb.ids() == ("K1", "K5")
    two = parse_delta({"operations": [{"op": "delete", "id": "K1"}, {"op": "add", "entry": _entry("K1")}]})
    assert apply_delta(BASE, two).ids() == ("K2", "K3", "K1")


@pytest.mark.parametrize("delta, fragment", [
    ("not json", "not JSON"),
    ([], "must be an object"),
    ({"operations": []}, "non-empty"),
    ({"operations": [{"op": "delete", "id": "K1"}] * 3}, "unsafe: 3 operations"),
    ({"operations": [{"op": "paint"}]}, "needs 'op'"),
    ({"operations": [{"op": "add", "entry": {"id": "K9", "when": []}}]}, "unsafe"),
    ({"operations": [{"op": "add", "entry": {"id": "K9"}}]}, "no predicates"),
    ({"operations": [{"op": "modify", "id": "K1", "entry": _entry("K7")}]}, "keeps its id"),
    ({"operations": [{"op": "merge", "ids": ["K1"], "entry": _entry("K7")}]}, "two or more"),
    ({"operations": [{"op": "delete", "id": "K1", "why": "x"}]}, "unknown key"),
    ({"rationale": 3, "operations": [{"op": "delete", "id": "K1"}]}, "rationale"),
])
def test_malformed_or_unsafe_deltas_say_why(delta, fragment):
    with pytest.raises(KnowledgeFormatError, match=fragment):
        parse_delta(delta)


@pytest.mark.parametrize("ops, fragment", [
    ([{"op": "delete", "id": "K9"}], "no entry 'K9'"),
    ([{"op": "add", "entry": _entry("K1")}], "exists"),
    ([{"op": "delete", "id": "K1"}, {"op": "delete", "id": "K1"}], "no entry 'K1'"),
    ([{"op": "merge", "ids": ["K1", "K2"], "entry": _entry("K3")}], "belongs to another entry"),
])
def test_deltas_that_do_not_fit_the_base_are_rejected(ops, fragment):
    with pytest.raises(KnowledgeFormatError, match=fragment):
        apply_delta(BASE, parse_delta({"operations": ops}))


def test_diff():
    kb = apply_delta(BASE, parse_delta({"operations": [
        {"op": "delete", "id": "K1"}, {"op": "modify", "id": "K2", "entry": _entry("K2", ("segment_cap:12",))}]}))
    d = diff_bases(BASE, kb)
    assert d["removed"] == ["K1"] and d["added"] == []
    assert d["changed"] == {"K2": {"allowed": [["segment_cap:10"], ["segment_cap:12"]]}}
    assert diff_bases(BASE, BASE)["changed"] == {}


json_values = st.recursive(st.none() | st.booleans() | st.integers() | st.text(max_size=6),
                           lambda children: st.lists(children, max_size=3)
                           | st.dictionaries(st.sampled_from(["op", "id", "ids", "entry", "operations", "when",
                                                              "feature", "in", "allowed"]), children, max_size=4),
                           max_leaves=12)


@given(json_values)
def test_any_json_is_a_delta_or_a_domain_error(value):
    try:
        apply_delta(BASE, parse_delta(value))
    except KnowledgeFormatError:
        pass
