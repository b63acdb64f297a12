"""Options of the geometric decider and the knowledge tags it reads."""

from __future__ import annotations

import pytest

from parkmind.decision.geometric import GeometricDecider, GeometricOptions, read_rules
from parkmind.errors import ConfigError
from parkmind.knowledge.base import KnowledgeEntry
from parkmind.scene.builtin import builtin_scene


def test_unknown_option_keys_are_rejected_with_the_allowed_ones():
    with pytest.raises(ConfigError, match="unknown GeometricOptions key.*margn.*allowed"):
        GeometricOptions.from_mapping({"margn": 0.1})
    with pytest.raises(ConfigError, match="unknown"):
        GeometricDecider(edge_margn=0.1)


@pytest.mark.parametrize("bad", [{"edge_margin": -0.1}, {"max_segments": 13}, {"max_segments": 2.5},
                                 {"radius_factors": (0.5,)}, {"edge_margin": True}, {"sample_spacing": 0.0},
                                 {"hermite": 1}])
def test_bad_option_values_are_rejected(bad):
    with pytest.raises(ConfigError):
        GeometricOptions.from_mapping(bad)


def test_describe_returns_the_options_and_they_round_trip():
    d = GeometricDecider({"max_segments": 4}, segment_cost=2.5)
    info = d.describe()
    assert info["name"] == "geometric" and info["deterministic"] is True
    assert info["options"]["max_segments"] == 4 and info["options"]["segment_cost"] == 2.5
    assert GeometricOptions.from_mapping(info["options"]) == d.options


def _entry(allowed=(), forbidden=()):
    return KnowledgeEntry(id="k1", scene_description="test", allowed=allowed, forbidden=forbidden)


def test_tags_are_read_from_free_text_and_unknown_words_are_ignored():
    rules = read_rules((_entry(allowed=("keep it short (max_segments:3) and first_mode:forward",
                                        "note: this is free text"),
                               forbidden=("never enter head first: final_mode:forward.",)),))
    c = rules.constraints
    assert c.max_segments == 3
    assert c.first_modes == frozenset({1})
    assert c.final_modes == frozenset({-1})
    assert len(rules.applied) == 3 and not rules.ignored  # "note: this" is not a known key: free text


def test_malformed_and_contradictory_tags_are_reported_not_applied():
    rules = read_rules((_entry(allowed=("max_segments:zero", "stage:elsewhere", "segment_cap:40", "modes:fxr",
                                        "stage_box:1,0,0,1"),
                               forbidden=("final_mode:forward", "final_mode:reverse")),))
    assert rules.constraints.max_segments is None and rules.constraints.stage is None
    assert rules.constraints.final_modes == frozenset({-1})  # the second forbid would leave no mode
    assert any("contradicts" in i for i in rules.ignored)
    assert sum("not understood" in i for i in rules.ignored) == 5 and not rules.options


def test_levers_become_options_and_constraints():
    base = GeometricOptions()
    rules = read_rules((_entry(allowed=("segment_cap:10, turn_search:2", "try modes:rfr first",
                                        "stage_box:-1.5,6,2,5.5", "pocket_depth:9"),
                               forbidden=("modes:r", "stage_box:0,1,0,1")),
                        _entry(allowed=("segment_cap:12",))), base)
    assert rules.options["max_segments"] == 12  # raising caps combine by the largest
    assert rules.options["maneuver_budget"] == 2 * base.maneuver_budget and rules.options["maneuver_escalate_always"]
    only_extended = read_rules((_entry(allowed=("turn_search:1",)),), base).options
    assert only_extended == {"maneuver_escalate_always": True}
    assert rules.options["pocket_depth"] == 9
    c = rules.constraints
    assert c.sequences_first == ((-1, 1, -1),) and c.sequences_forbidden == frozenset({(-1,)})
    assert c.stage_box == (-1.5, 6.0, 2.0, 5.5) and c.stage_boxes_forbidden == ((0.0, 1.0, 0.0, 1.0),)
    GeometricOptions.from_mapping({**base.to_dict(), **rules.options})  # valid options


def test_retrieved_entries_are_read_as_given():
    from parkmind.knowledge import KnowledgeBase, Predicate

    entry = KnowledgeEntry("k1", "", (Predicate("goal_kind", ("parallel_slot",)),), forbidden=("final_mode:reverse",))
    kb = KnowledgeBase((entry,))
    assert read_rules(kb.retrieve(builtin_scene("bay-reverse-01"))).constraints.final_modes == frozenset({1, -1})
    assert read_rules(kb.retrieve(builtin_scene("parallel-01"))).constraints.final_modes == frozenset({1})
