"""The revisers: the geometric reviser's candidates, and the openai reviser through a loopback
server (a good delta, a malformed one, an unsafe one, a timeout)."""

from __future__ import annotations

import json

import pytest

from parkmind.decision.llm import RetryPolicy
from parkmind.errors import ConfigError
from parkmind.evolve.dossier import item_from_record
from parkmind.evolve.revisers import make_reviser
from parkmind.evolve.revisers.base import RevisionRequest
from parkmind.evolve.revisers.geometric import GeometricReviser, applicability
from parkmind.evolve.revisers.openai import OpenAIReviser, build_revision_messages
from parkmind.knowledge import KnowledgeBase, KnowledgeEntry, Predicate
from parkmind.knowledge.delta import apply_delta
from parkmind.knowledge.features import scene_features
from parkmind.scene.builtin import builtin_scene

FAST = RetryPolicy(max_retries=1, backoff_initial=0.01, backoff_factor=1.0, backoff_max=0.01)


def _record(scene_name, *, error="geometric decider found no plan: no sequence of at most 8 single-gear segments",
            plan=None, evidence=None, retrieved=(),
            notes=("search from the goal: budget, 6000 states, 30000 connections estimated, 2.1 s",)):
    return {"scene_id": scene_name, "scene": {"spec": scene_name, "family": scene_name.rsplit("-", 1)[0]},
            "knowledge_version": "kb-x", "knowledge_retrieved": list(retrieved), "outcome": "failed",
            "planning": {"status": "attempts_exhausted", "message": "3 attempts failed"},
            "attempts_detail": [{"index": 0, "success": False, "status": "no_plan" if plan is None else "segment_failed",
                                 "plan": plan, "proposal_error": None if plan else error,
                                 "proposal_notes": list(notes),
                                 "evidence": evidence}]}


def _item(scene_name, **kw):
    return item_from_record("D0001", _record(scene_name, **kw), scene_features(builtin_scene(scene_name)))


def test_patterns_of_a_no_plan_failure():
    item = _item("garage-04")
    assert {"no_plan", "search_budget"} <= set(item.patterns) and item.features["goal_kind"] == "garage"


def test_a_final_segment_failure_gives_mode_and_sequence_levers():
    plan = {"segments": [{"anchor": [0, 0, 0], "mode": "forward"}, {"anchor": [1, 1, 0], "mode": "reverse"}]}
    item = _item("bay-reverse-04", plan=plan, evidence={"stage": "solve", "failed_segment": 1,
                                                         "segment_status": "collision", "worst": {"kind": "obstacle"}},
                 notes=("search from the goal: found, 40 states, 300 connections estimated, 0.2 s",))
    assert {"final_failed:reverse", "collision", "sequence:fr"} <= set(item.patterns)
    labels = [label for label, _ in GeometricReviser().candidates(item, KnowledgeBase(), 8)]
    assert labels == ["add final entry forward", "add not FR"]
    delta = GeometricReviser().candidates(item, KnowledgeBase(), 8)[0][1]
    assert "final_mode:reverse" in delta.operations[0].entry.forbidden[0]


def test_the_geometric_reviser_proposes_in_order_and_skips_what_was_tried():
    item = _item("garage-04")
    reviser = GeometricReviser()
    first = reviser.revise(RevisionRequest(item, KnowledgeBase()))
    entry = first.delta.operations[0].entry
    assert "segment_cap:10" in entry.allowed[0] and entry.id == "K1" and entry.family == ("garage",)
    assert [p.feature for p in entry.when] == ["goal_kind", "goal_lateral_free", "corridor_width"]
    assert all(p.holds(scene_features(builtin_scene("garage-04"))) for p in entry.when)
    second = reviser.revise(RevisionRequest(item, KnowledgeBase(), earlier=({"delta": first.delta.to_dict()},)))
    allowed = second.delta.operations[0].entry.allowed[0]
    assert "segment_cap:12" in allowed and "turn_search:2" in allowed
    tried = tuple({"delta": d.to_dict()} for _, d in reviser.candidates(item, KnowledgeBase(), 8))
    assert reviser.revise(RevisionRequest(item, KnowledgeBase(), earlier=tried)).exhausted


def test_a_tried_candidate_whose_description_quoted_other_patterns_is_not_proposed_again():
    # the dossier's patterns grow with each rejected candidate, and the entry's description quotes
    # them: the same lever with new words is the same candidate (seen in the shipped evolution:
    # segment_cap:10 proposed twice for train-dead-end-002)
    item = _item("garage-04")
    reviser = GeometricReviser()
    first = reviser.revise(RevisionRequest(item, KnowledgeBase())).delta.to_dict()
    reworded = dict(first, operations=[dict(op, entry=dict(op["entry"], scene_description="other words"))
                                       for op in first["operations"]])
    second = reviser.revise(RevisionRequest(item, KnowledgeBase(), earlier=({"delta": reworded},)))
    assert "segment_cap:12" in second.delta.operations[0].entry.allowed[0]


def test_an_entry_that_misses_the_scene_on_its_bounds_is_widened_and_two_are_merged():
    features = scene_features(builtin_scene("garage-04"))
    tight = [Predicate("goal_kind", ("garage",)), Predicate("goal_lateral_free", high=features.goal_lateral_free - 0.3)]
    allowed = ("plan up to 10 segments with a deeper multi-point-turn search (segment_cap:10, turn_search:1)",)
    one = KnowledgeBase((KnowledgeEntry("K1", "garages", tuple(tight), allowed),))
    label, delta = GeometricReviser().candidates(_item("garage-04"), one, 8)[0]
    assert label.startswith("widen K1") and delta.operations[0].op == "modify"
    widened = apply_delta(one, delta).entry("K1")
    assert all(p.holds(features) for p in widened.when)
    two = KnowledgeBase((one.entries[0], KnowledgeEntry("K2", "garages", tuple(tight), allowed)))
    label, delta = GeometricReviser().candidates(_item("garage-04"), two, 8)[0]
    assert label.startswith("merge K1 and K2") and len(apply_delta(two, delta)) == 1


def test_applicability_holds_for_the_scene_and_tighter_ones_of_its_kind():
    from parkmind.scene.builtin import FAMILIES

    base = scene_features(FAMILIES["dead-end"](corridor_width=5.0, pocket_width=3.0))
    tighter = scene_features(FAMILIES["dead-end"](corridor_width=4.7, pocket_width=3.0))
    wider = scene_features(FAMILIES["dead-end"](corridor_width=5.8, pocket_width=3.0))
    when = applicability(base.to_dict())
    assert all(p.holds(base) for p in when) and all(p.holds(tighter) for p in when)
    assert not all(p.holds(wider) for p in when)


def test_registry():
    assert make_reviser("geometric").name == "geometric"
    with pytest.raises(ConfigError, match="unknown reviser"):
        make_reviser("oracle")
    with pytest.raises(ConfigError, match="needs --base-url"):
        make_reviser("openai", model="m")


# -- the openai reviser -------------------------------------------------------------------------------------
GOOD = {"rationale": "garages this tight need more segments",
        "operations": [{"op": "add", "entry": {"id": "K1", "scene_description": "tight garages",
                                               "when": [{"feature": "goal_kind", "in": ["garage"]}],
                                               "allowed": ["up to 12 segments (segment_cap:12)"]}}]}


def _reviser(server, **kw):
    kw.setdefault("retry", FAST)
    return OpenAIReviser(server.url, "scripted-model", api_key="sk-test-reviser-key-0123456789", timeout=1.0, **kw)


def test_openai_reviser_good_malformed_unsafe_and_timeout(llm_server, llm):
    LLM = llm
    item = _item("garage-04")
    reviser = _reviser(llm_server)
    llm_server.push(LLM.completion("```json\n" + json.dumps(GOOD) + "\n```"))
    good = reviser.revise(RevisionRequest(item, KnowledgeBase()))
    assert good.error is None and good.delta.operations[0].entry.id == "K1"
    sent = llm_server.requests[-1]["json"]
    text = sent["messages"][1]["content"]
    assert "garage-04" in text and "goal_kind" in text and "segment_cap" in text and "no_plan" in text
    assert sent["response_format"] == {"type": "json_object"}
    assert "sk-test-reviser-key" not in json.dumps(good.calls)

    llm_server.push(LLM.completion("I would add an entry about garages."))
    bad = reviser.revise(RevisionRequest(item, KnowledgeBase()))
    assert bad.delta is None and bad.error.startswith("malformed reply")

    unsafe = {"operations": [{"op": "add", "entry": {"id": "K1", "scene_description": "everything", "when": []}}]}
    llm_server.push(LLM.completion(json.dumps(unsafe)))
    rejected = reviser.revise(RevisionRequest(item, KnowledgeBase()))
    assert rejected.delta is None and "unsafe" in rejected.error

    llm_server.push(LLM.Reply(action="hang"), LLM.Reply(action="hang"))
    timeout = reviser.revise(RevisionRequest(item, KnowledgeBase()))
    assert timeout.delta is None and timeout.error.startswith("server:") and "timed out" in timeout.error


def test_revision_prompt_lists_earlier_candidates_and_entries():
    item = _item("garage-04")
    kb = KnowledgeBase((KnowledgeEntry("K7", "old", (Predicate("goal_kind", ("open",)),)),))
    messages = build_revision_messages(RevisionRequest(item, kb, earlier=({"candidate": 3, "delta": GOOD,
                                                                          "outcome": "rejected",
                                                                          "reason": "regression: x"},)))
    text = messages[1]["content"]
    assert "candidate 3" in text and "regression: x" in text and '"K7"' in text and kb.version in text
