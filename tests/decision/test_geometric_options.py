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


@pytest.mark.parametrize("bad", [{"edge_margin": -0.1}, {"max_segments": 9}, {"max_segments": 2.5},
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


def _entry(allowed=(), forbidden=(), applies_to=("*",)):
    return KnowledgeEntry(id="k1", scene_description="test", applies_to=applies_to, allowed=allowed, forbidden=forbidden)


def test_tags_are_read_from_free_text_and_unknown_words_are_ignored():
    scene = builtin_scene("bay-reverse-01")
    rules = read_rules((_entry(allowed=("keep it short (max_segments:3) and first_mode:forward",
                                        "note: this is free text"),
                               forbidden=("never enter head first: final_mode:forward",)),), scene)
    c = rules.constraints
    assert c.max_segments == 3
    assert c.first_modes == frozenset({1})
    assert c.final_modes == frozenset({-1})
    assert len(rules.applied) == 3 and not rules.ignored  # "note: this" is not a known key: free text


def test_malformed_and_contradictory_tags_are_reported_not_applied():
    scene = builtin_scene("bay-reverse-01")
    rules = read_rules((_entry(allowed=("max_segments:zero", "stage:elsewhere"),
                               forbidden=("final_mode:forward", "final_mode:reverse")),), scene)
    assert rules.constraints.max_segments is None and rules.constraints.stage is None
    assert rules.constraints.final_modes == frozenset({-1})  # the second forbid would leave no mode
    assert any("contradicts" in i for i in rules.ignored)
    assert sum("not understood" in i for i in rules.ignored) == 2


def test_entries_for_other_families_are_not_applied():
    scene = builtin_scene("bay-reverse-01")
    rules = read_rules((_entry(forbidden=("final_mode:reverse",), applies_to=("parallel",)),), scene)
    assert rules.constraints.final_modes == frozenset({1, -1}) and not rules.applied
