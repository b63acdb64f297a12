"""Scene limits: sizes, coordinate ranges and headings are checked before any geometry is built."""

import json
import math

import pytest

from parkmind.errors import SceneFormatError
from parkmind.io import load_scene
from parkmind.io.scene_json import scene_from_dict, scene_from_json, scene_to_dict
from parkmind.scene import limits
from parkmind.scene.vehicle import VehicleParams, vehicle_preset


def _base() -> dict:
    return json.loads(json.dumps(scene_to_dict(load_scene("bay-reverse-01"))))


@pytest.mark.parametrize("edit, fragment", [
    (lambda d: d.__setitem__("goal", [d["goal"][0], d["goal"][1], 1e308]), "heading"),
    (lambda d: d.__setitem__("start", [d["start"][0], d["start"][1], -2e3]), "heading"),
    (lambda d: d["obstacles"].append([[3 + math.cos(a), -8 + math.sin(a)] for a in
                                      (2 * math.pi * i / 100_000 for i in range(100_000))]), "vertices"),
    (lambda d: d["obstacles"].append([[1e6, 1e6], [1e6 + 1, 1e6], [1e6, 1e6 + 1]]), "outside the workspace"),
    (lambda d: d.__setitem__("workspace", [[-1e12, -1e12], [1e12, -1e12], [1e12, 1e12], [-1e12, 1e12]]), "coordinate"),
    (lambda d: d.__setitem__("workspace", [[-1e5, -20], [1e5, -20], [1e5, 20], [-1e5, 20]]), "across"),
])
def test_out_of_range_scenes_are_rejected(edit, fragment):
    data = _base()
    edit(data)
    with pytest.raises(SceneFormatError, match=fragment):
        scene_from_dict(data)


def test_too_many_obstacles():
    data = _base()
    data["obstacles"] = [[[0, 0], [0.1, 0], [0, 0.1]]] * (limits.MAX_OBSTACLES + 1)
    with pytest.raises(SceneFormatError, match="obstacles"):
        scene_from_dict(data)


def test_deep_duplicate_and_nonfinite_json():
    text = json.dumps(_base())
    with pytest.raises(SceneFormatError, match="nested"):
        scene_from_json("[" * 100_000)
    with pytest.raises(SceneFormatError, match="duplicate key 'name'"):
        scene_from_json(text[:-1] + ', "name": "again"}')


@pytest.mark.parametrize("change, fragment", [
    ({"wheelbase": 10.0}, "wheelbase"),
    ({"length": 1e-300}, "length"),
    ({"width": 1e-300}, "width"),
    ({"max_speed": 1e9}, "max_speed"),
])
def test_vehicle_sanity(change, fragment):
    sedan = vehicle_preset("sedan")
    fields = {k: getattr(sedan, k) for k in ("length", "width", "wheelbase", "rear_overhang", "min_turning_radius",
                                              "max_speed")}
    with pytest.raises(SceneFormatError, match=fragment):
        VehicleParams(**{**fields, **change})


def test_max_steer_and_turning_radius_must_agree():
    data = _base()
    data["vehicle"] = {"length": 4.5, "width": 1.85, "wheelbase": 2.7, "rear_overhang": 0.9,
                       "max_steer": 0.5, "min_turning_radius": 5.0}
    with pytest.raises(SceneFormatError, match="agree"):
        scene_from_dict(data)
    data["vehicle"]["min_turning_radius"] = 2.7 / math.tan(0.5)
    assert scene_from_dict(data).vehicle.min_turning_radius == pytest.approx(2.7 / math.tan(0.5))
