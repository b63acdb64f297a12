"""Scene JSON: malformed-input table, exact round trip, far-from-origin scenes."""

from __future__ import annotations

import copy
import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from parkmind.errors import CollisionError, SceneFormatError, UnknownPresetError
from parkmind.io import load_scene, read_scene_json, scene_from_dict, scene_to_dict, scene_to_json, write_scene_json
from parkmind.scene.vehicle import SEDAN, VehicleParams

# A 30 m x 20 m lot: a box and a nonconvex L-shaped obstacle along the bottom edge.
BASE = {
    "name": "two-boxes",
    "family": "test",
    "description": "unit-test scene",
    "vehicle": "sedan",
    "workspace": [[0.0, 0.0], [30.0, 0.0], [30.0, 20.0], [0.0, 20.0]],
    "obstacles": [
        [[10.0, 0.0], [14.0, 0.0], [14.0, 5.0], [10.0, 5.0]],
        [[18.0, 0.0], [24.0, 0.0], [24.0, 2.0], [20.0, 2.0], [20.0, 6.0], [18.0, 6.0]],
    ],
    "start": [5.0, 12.0, 0.0],
    "goal": [20.0, 12.0, 0.25],
    "params": {"gap": 0.4},
}


def variant(**changes):
    data = copy.deepcopy(BASE)
    for key, value in changes.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    return json.dumps(data)


def raw(text_fragment: str) -> str:
    """BASE with the "start" value replaced by literal JSON text (NaN, Infinity, 1e999 ...)."""
    text = json.dumps(BASE)
    return text.replace('"start": [5.0, 12.0, 0.0]', f'"start": {text_fragment}')


BAD_OBSTACLE = json.dumps(BASE).replace("[18.0, 6.0]]", "[18.0, NaN]]")

CASES = [
    # (id, content, exception, substrings of the message)
    ("syntax", '{"name": "x",\n  "workspace": [}', SceneFormatError, ["line 2", "column 17", "invalid JSON"]),
    ("empty", "", SceneFormatError, ["is empty"]),
    ("whitespace", "  \n ", SceneFormatError, ["is empty"]),
    ("top-list", "[1, 2]", SceneFormatError, ["top level must be a JSON object", "a list"]),
    ("top-number", "3", SceneFormatError, ["top level must be a JSON object", "a number"]),
    ("missing-start", variant(start=None), SceneFormatError, ["'start'", "required field is missing"]),
    ("missing-vehicle", variant(vehicle=None), SceneFormatError, ["'vehicle'", "required"]),
    ("missing-obstacles", variant(obstacles=None), SceneFormatError, ["'obstacles'", "required"]),
    ("unknown-key", variant(obstacle=[]), SceneFormatError, ["'obstacle'", "unknown field", "obstacles"]),
    ("duplicate-key", '{"start": [0, 0, 0], "start": [1, 1, 1]}', SceneFormatError, ["duplicate key", "start"]),
    ("name-number", variant(name=7), SceneFormatError, ["'name'", "must be a string"]),
    ("name-empty", variant(name=""), SceneFormatError, ["'name'", "must not be empty"]),
    ("vertex-string", variant(workspace=[[0, 0], ["30", 0], [30, 20], [0, 20]]), SceneFormatError,
     ["'workspace[1][0]'", "must be a number", "'30'"]),
    ("vertex-bool", variant(workspace=[[0, 0], [30, 0], [30, True], [0, 20]]), SceneFormatError,
     ["'workspace[2][1]'", "must be a number"]),
    ("vertex-triple", variant(workspace=[[0, 0], [30, 0, 1], [30, 20], [0, 20]]), SceneFormatError,
     ["'workspace[1]'", "has 3 entries, expected 2", "[x, y]"]),
    ("obstacles-not-list", variant(obstacles={"a": 1}), SceneFormatError, ["'obstacles'", "must be a list"]),
    ("nan-obstacle", BAD_OBSTACLE, SceneFormatError, ["'obstacles[1][5][1]'", "finite", "nan"]),
    ("nan-start", raw("[NaN, 12.0, 0.0]"), SceneFormatError, ["'start[0]'", "finite"]),
    ("infinity-start", raw("[5.0, Infinity, 0.0]"), SceneFormatError, ["'start[1]'", "finite"]),
    ("neg-infinity-start", raw("[5.0, 12.0, -Infinity]"), SceneFormatError, ["'start[2]'", "finite"]),
    ("overflow-start", raw("[1e999, 12.0, 0.0]"), SceneFormatError, ["'start[0]'", "finite"]),
    ("start-pair", variant(start=[5.0, 12.0]), SceneFormatError, ["'start[2]'", "missing entry 2", "[x, y, theta]"]),
    ("goal-string", variant(goal="home"), SceneFormatError, ["'goal'", "[x, y, theta]"]),
    ("two-vertices", variant(obstacles=[[[1, 1], [2, 2]]]), SceneFormatError, ["'obstacles[0]'", "at least 3 vertices"]),
    ("closed-two-vertices", variant(obstacles=[[[1, 1], [2, 2], [1, 1]]]), SceneFormatError,
     ["'obstacles[0]'", "at least 3 vertices"]),
    ("collinear", variant(obstacles=[BASE["obstacles"][0], [[1, 1], [2, 2], [3, 3]]]), SceneFormatError,
     ["'obstacles[1]'", "zero area"]),
    ("bowtie-obstacle", variant(obstacles=[BASE["obstacles"][0], [[20, 0], [24, 4], [24, 0], [20, 5]]]),
     SceneFormatError, ["'obstacles[1]'", "not a simple polygon"]),
    ("bowtie-workspace", variant(workspace=[[0, 0], [30, 20], [30, 0], [0, 25]]), SceneFormatError,
     ["'workspace'", "not a simple polygon"]),
    ("start-in-obstacle", variant(start=[11.0, 3.0, 0.0]), CollisionError, ["start pose", "obstacles[0]"]),
    ("goal-outside", variant(goal=[28.0, 12.0, 0.0]), CollisionError, ["goal pose", "leaves the workspace"]),
    ("unknown-preset", variant(vehicle="truck"), UnknownPresetError, ["'vehicle'", "'truck'", "sedan", "tpcap"]),
    ("vehicle-number", variant(vehicle=3), SceneFormatError, ["'vehicle'", "preset name"]),
    ("vehicle-missing-field", variant(vehicle={"length": 4.5, "width": 1.8, "rear_overhang": 0.9,
                                               "min_turning_radius": 5.0}),
     SceneFormatError, ["'vehicle'", "wheelbase"]),
    ("vehicle-negative-width", variant(vehicle={**SEDAN.to_dict(), "width": -1.0}), SceneFormatError,
     ["'vehicle.width'", "> 0"]),
    ("vehicle-string-length", variant(vehicle={**SEDAN.to_dict(), "length": "4.5"}), SceneFormatError,
     ["'vehicle.length'", "finite number"]),
    ("vehicle-unknown-field", variant(vehicle={**SEDAN.to_dict(), "colour": "red"}), SceneFormatError,
     ["'vehicle'", "colour"]),
    ("vehicle-bad-steer", variant(vehicle={"length": 4.5, "width": 1.8, "wheelbase": 2.7, "rear_overhang": 0.9,
                                           "max_steer": 2.0}),
     SceneFormatError, ["'vehicle.max_steer'", "(0, pi/2)"]),
    ("params-string", variant(params={"gap": "wide"}), SceneFormatError, ["'params.gap'", "must be a number"]),
    ("params-nan", json.dumps(BASE).replace('"gap": 0.4', '"gap": NaN'), SceneFormatError, ["'params.gap'", "finite"]),
]


@pytest.mark.parametrize(("content", "exc_type", "needles"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_malformed_scene_json(tmp_path, content, exc_type, needles):
    path = tmp_path / "bad-scene.json"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(exc_type) as info:
        load_scene(path)
    message = str(info.value)
    for needle in ["bad-scene.json", *needles]:
        assert needle in message, f"{needle!r} not in {message!r}"


def test_valid_base_scene_loads(tmp_path):
    path = tmp_path / "ok.json"
    path.write_text(json.dumps(BASE), encoding="utf-8")
    scene = load_scene(str(path))
    assert scene.name == "two-boxes" and scene.family == "test" and scene.vehicle == SEDAN
    assert len(scene.obstacles) == 2 and scene.origin == (0.0, 0.0)
    assert scene.params == {"gap": 0.4} and scene.source == str(path)
    # the nonconvex obstacle keeps its vertex order
    assert [list(c) for c in scene.obstacles[1].exterior.coords[:-1]] == BASE["obstacles"][1]


def test_round_trip_is_exact(tmp_path):
    scene = scene_from_dict(BASE)
    assert scene_to_dict(scene) == BASE
    path = tmp_path / "out.json"
    write_scene_json(scene, path)
    again = read_scene_json(path)
    assert scene_to_dict(again) == BASE
    assert json.loads(path.read_text()) == BASE


def test_custom_vehicle_written_as_object_and_preset_as_name():
    custom = {**SEDAN.to_dict(), "width": 2.0, "name": "wide"}
    scene = scene_from_dict({**BASE, "vehicle": custom})
    out = scene_to_dict(scene)
    assert out["vehicle"] == {**custom, "width": 2.0}
    assert scene_from_dict(out).vehicle == scene.vehicle
    assert scene_to_dict(scene_from_dict(BASE))["vehicle"] == "sedan"


def test_vehicle_object_with_max_steer():
    vehicle = {"length": 4.5, "width": 1.85, "wheelbase": 2.7, "rear_overhang": 0.9, "max_steer": 0.5}
    scene = scene_from_dict({**BASE, "vehicle": vehicle})
    assert math.isclose(scene.vehicle.max_steer, 0.5, rel_tol=1e-12)
    assert isinstance(scene.vehicle, VehicleParams)


def test_empty_obstacle_list_is_allowed():
    scene = scene_from_dict({**BASE, "obstacles": []})
    assert scene.obstacles == () and scene.free_space.equals(scene.workspace)


def test_errors_without_source_have_no_file_prefix():
    with pytest.raises(SceneFormatError, match=r"^field 'start'"):
        scene_from_dict({k: v for k, v in BASE.items() if k != "start"})


def test_several_problems_are_listed():
    data = {**BASE, "start": [None, 0, 0], "goal": "x"}
    with pytest.raises(SceneFormatError) as info:
        scene_from_dict(data, source="s.json")
    assert "start[0]" in str(info.value) and "also: goal" in str(info.value)


def test_written_file_has_one_obstacle_per_line():
    text = scene_to_json(scene_from_dict(BASE))
    lines = text.splitlines()
    assert lines[0] == "{" and lines[-1] == "}"
    assert sum(line.startswith("    [[") for line in lines) == len(BASE["obstacles"])


def shifted(dx: float, dy: float) -> dict:
    data = copy.deepcopy(BASE)
    data["workspace"] = [[x + dx, y + dy] for x, y in data["workspace"]]
    data["obstacles"] = [[[x + dx, y + dy] for x, y in o] for o in data["obstacles"]]
    data["start"] = [data["start"][0] + dx, data["start"][1] + dy, data["start"][2]]
    data["goal"] = [data["goal"][0] + dx, data["goal"][1] + dy, data["goal"][2]]
    return data


def test_far_from_origin_uses_local_frame(tmp_path):
    data = shifted(1.0e9 + 0.123456789, -2.0e9 + 0.987654321)
    path = tmp_path / "far.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    scene = load_scene(path)
    assert scene.origin != (0.0, 0.0)
    xs, ys = scene.workspace.exterior.xy
    assert max(map(abs, xs)) < 100.0 and max(map(abs, ys)) < 100.0  # local coordinates are small
    assert max(abs(v) for v in (scene.start.x, scene.start.y, scene.goal.x, scene.goal.y)) < 100.0
    world_start = scene.to_world(scene.start).as_list()
    assert all(math.isclose(a, b, rel_tol=0.0, abs_tol=1e-9) for a, b in zip(world_start, data["start"]))
    world_ws = scene.world_xy(list(scene.workspace.exterior.coords)[:-1]).tolist()
    assert world_ws == data["workspace"]
    # geometry in the local frame is the same as near the origin
    near = scene_from_dict(BASE)
    assert math.isclose(scene.free_space.area, near.free_space.area, rel_tol=1e-12)
    out = tmp_path / "far-out.json"
    write_scene_json(scene, out)
    again = json.loads(out.read_text())
    for key in ("workspace", "obstacles", "start", "goal"):
        assert again[key] == data[key], key


@settings(max_examples=25, deadline=None)
@given(
    dx=st.floats(min_value=-1e10, max_value=1e10, allow_nan=False),
    dy=st.floats(min_value=-1e10, max_value=1e10, allow_nan=False),
)
def test_round_trip_anywhere(dx, dy):
    data = shifted(dx, dy)
    scene = scene_from_dict(data)
    assert max(abs(v) for v in scene.workspace.bounds) < 2 * 1.0e3 + 100.0  # always a small local frame
    out = scene_to_dict(scene)
    for key in ("workspace", "obstacles", "start", "goal"):
        assert _max_abs_diff(out[key], data[key]) <= 1e-9, key


def _max_abs_diff(a, b) -> float:
    if isinstance(a, list):
        assert len(a) == len(b)
        return max((_max_abs_diff(x, y) for x, y in zip(a, b)), default=0.0)
    return abs(a - b)


def test_write_to_missing_directory(tmp_path):
    with pytest.raises(SceneFormatError, match="cannot write"):
        write_scene_json(scene_from_dict(BASE), tmp_path / "no" / "such" / "dir.json")


def test_builtin_suite_round_trips_through_json():
    builtin = pytest.importorskip("parkmind.scene.builtin", reason="parkmind.scene.builtin not written yet")
    if not hasattr(builtin, "builtin_names"):
        pytest.skip("parkmind.scene.builtin has no builtin_names yet")
    for name in builtin.builtin_names():
        scene = builtin.builtin_scene(name)
        data = json.loads(scene_to_json(scene))
        again = scene_from_dict(data, source=name)
        assert scene_to_dict(again) == data, name
        assert again.free_space.symmetric_difference(scene.free_space).area < 1e-9, name
