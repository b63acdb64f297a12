"""Applicability predicates: checking, evaluation, files."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from parkmind.errors import KnowledgeFormatError
from parkmind.knowledge import Predicate
from parkmind.knowledge.features import scene_features
from parkmind.scene.builtin import builtin_scene


@pytest.fixture(scope="module")
def bay():
    return scene_features(builtin_scene("bay-reverse-04"))


def test_membership_and_ranges(bay):
    assert Predicate("goal_kind", ("perpendicular_bay", "garage")).holds(bay)
    assert not Predicate("goal_kind", ("parallel_slot",)).holds(bay)
    assert Predicate("goal_lateral_free", high=bay.goal_lateral_free).holds(bay)  # closed range
    assert not Predicate("goal_lateral_free", high=bay.goal_lateral_free - 0.01).holds(bay)
    assert Predicate("corridor_width", low=4.0, high=6.0).holds(bay)
    assert Predicate("goal_enclosed_three_sides", (True,)).holds(bay)


@pytest.mark.parametrize("kwargs, fragment", [
    (dict(feature="goal_colour", values=("red",)), "unknown feature"),
    (dict(feature="goal_kind", low=1.0), "takes 'in'"),
    (dict(feature="goal_kind", values=("castle",)), "not a value"),
    (dict(feature="corridor_width"), "needs 'in'"),
    (dict(feature="corridor_width", low=5.0, high=4.0), "min 5.0 > max 4.0"),
    (dict(feature="corridor_width", high=float("nan")), "finite"),
    (dict(feature="corridor_width", values=(1.0,), low=0.0), "either"),
    (dict(feature="goal_enclosed_three_sides", values=(1,)), "not a value"),
])
def test_bad_predicates_are_rejected(kwargs, fragment):
    with pytest.raises(KnowledgeFormatError, match=fragment):
        Predicate(**kwargs)


def test_describe_shows_units_and_scene_values(bay):
    text = Predicate("corridor_width", low=4.0, high=5.5).describe(bay)
    assert text.startswith("4 <= corridor_width <= 5.5 m (scene: ") and text.endswith(" m)")


@given(low=st.floats(-50, 50), width=st.floats(0, 50))
def test_dict_round_trip(low, width):
    p = Predicate("corridor_width", low=low, high=low + width)
    assert Predicate.from_dict(p.to_dict()) == p
    q = Predicate("goal_kind", ("garage", "open"))
    assert Predicate.from_dict(q.to_dict()) == q


@given(st.one_of(st.none(), st.integers(), st.text(), st.lists(st.integers()),
                 st.dictionaries(st.text(max_size=8), st.one_of(st.none(), st.floats(), st.text(max_size=8)))))
def test_any_json_value_is_a_predicate_or_a_domain_error(value):
    try:
        Predicate.from_dict(value)
    except KnowledgeFormatError:
        pass
