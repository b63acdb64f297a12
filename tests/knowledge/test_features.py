"""Scene features from the geometry alone."""

from __future__ import annotations

import math

import pytest

from parkmind.io import load_scene
from parkmind.knowledge.features import FEATURES, KINDS, SceneFeatures, scene_features, surroundings
from parkmind.scene.builtin import FAMILIES, builtin_scene
from parkmind.scene.pose import Pose

TPCAP = "/work/shared/data/tpcap"


@pytest.mark.parametrize("name, kind, entry", [
    ("bay-reverse-01", "perpendicular_bay", "front"),
    ("parallel-03", "parallel_slot", "left"),
    ("angled-01", "angled_slot", "rear"),
    ("garage-04", "garage", "rear"),
    ("dead-end-02", "corridor", "rear"),
    ("l-corridor-05", "perpendicular_bay", "front"),
])
def test_goal_kinds_of_the_builtin_families(name, kind, entry):
    f = scene_features(builtin_scene(name))
    assert f.goal_kind == kind and f.goal_entry_side == entry


def test_free_distances_are_exact_for_a_bay():
    # bay-reverse: 2.60 m bay pitch, the ego and the parked neighbours (1.85 m wide) centred in their
    # bays, so each flank is 2.60 - 1.85 = 0.75 m from the neighbour's flank
    scene = FAMILIES["bay-reverse"](aisle_width=6.0, bay_width=2.6)
    f = scene_features(scene)
    assert f.goal_left_free == pytest.approx(0.75, abs=1e-6) and f.goal_right_free == pytest.approx(0.75, abs=1e-6)
    assert f.goal_lateral_free == pytest.approx(1.5, abs=1e-6)
    assert f.slot_width_ratio == pytest.approx((1.5 + 1.85) / 1.85, abs=1e-3)
    assert f.goal_rear_free == pytest.approx(0.30, abs=1e-6)  # rear bumper 0.30 m from the back wall
    assert f.corridor_width == pytest.approx(0.30 + 5.0 - 4.5 + 6.0 - 0.30, abs=0.35)
    assert f.corridor_angle == pytest.approx(90.0, abs=1.0)


def test_corridor_angle_follows_the_bay_angle():
    angles = [scene_features(FAMILIES["angled"](bay_angle=math.radians(a), aisle_width=5.5)).corridor_angle
              for a in (45, 60, 75)]
    assert angles == sorted(angles) and angles[0] < 60.0 < angles[-1]


def test_tighter_scenes_have_smaller_free_space():
    wide = scene_features(FAMILIES["parallel"](slot_length=6.5, street_width=6.5))
    tight = scene_features(FAMILIES["parallel"](slot_length=5.9, street_width=5.0))
    assert tight.goal_longitudinal_free < wide.goal_longitudinal_free
    assert tight.corridor_width < wide.corridor_width
    assert tight.slot_length_ratio == pytest.approx((tight.goal_longitudinal_free + 4.5) / 4.5, abs=1e-3)


def test_tpcap_cases_get_features_without_a_family():
    for i in (1, 5, 7):
        try:
            scene = load_scene(f"{TPCAP}/Case{i}.csv")
        except Exception as exc:  # the shared data may be absent on another machine
            pytest.skip(f"TPCAP case not available: {exc}")
        f = scene_features(scene)
        assert f.goal_kind in KINDS and f.goal_kind != "open"  # every public case parks in a slot or bay
        assert 0.0 <= f.rho_goal <= 1.0 and f.start_goal_distance > 0


def test_every_feature_is_documented_with_a_type_and_unit():
    f = scene_features(builtin_scene("garage-04"))
    assert isinstance(f, SceneFeatures)
    for name, spec in FEATURES.items():
        value = f.value(name)
        assert spec.description and spec.type in ("kind", "side", "bool", "int", "float")
        if spec.numeric:
            assert isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        if spec.choices:
            assert value in spec.choices
    assert "garage" in f.summary()


def test_surroundings_of_an_open_pose():
    scene = builtin_scene("dead-end-01")
    s = surroundings(scene, Pose(-22.0, 3.9, 0.0))  # in the street behind the parked car, facing the end
    assert s.free["front"] > 2.0 and "front" not in s.tight
    assert s.free["left"] == pytest.approx(5.5 - 3.9 - 1.85 / 2, abs=1e-6) and "left" in s.walls
