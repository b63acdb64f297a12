"""Vehicle presets and VehicleParams validation."""

from __future__ import annotations

import math

import pytest

from parkmind.errors import SceneFormatError, UnknownPresetError
from parkmind.scene.vehicle import PRESETS, VehicleParams, vehicle_preset


def test_sedan_preset_matches_the_paper_and_its_turning_circle():
    v = vehicle_preset("sedan")
    assert (v.length, v.width, v.wheelbase, v.rear_overhang, v.min_turning_radius) == (4.5, 1.85, 2.7, 0.9, 5.0)
    assert v.front_overhang == pytest.approx(0.9)
    assert v.max_steer == pytest.approx(math.atan(2.7 / 5.0))
    assert v.center_offset == pytest.approx(1.35)
    assert v.circumradius == pytest.approx(math.hypot(3.6, 0.925))
    # the outer front corner at full lock sweeps ~6.9 m around the turning centre
    outer_front = math.hypot(v.min_turning_radius + v.half_width, v.length - v.rear_overhang)
    assert outer_front == pytest.approx(6.93, abs=0.01)


def test_presets_and_unknown_preset_message():
    assert set(PRESETS) == {"sedan", "tpcap", "diffdrive"}
    assert vehicle_preset("tpcap").max_steer == pytest.approx(0.7)
    dd = vehicle_preset("diffdrive")
    assert dd.min_turning_radius == 0.0 and dd.max_curvature == math.inf and dd.max_steer == 0.0
    with pytest.raises(UnknownPresetError, match="unknown vehicle preset 'truck'; known: diffdrive, sedan, tpcap"):
        vehicle_preset("truck")


def test_from_mapping_accepts_max_steer_and_rejects_bad_fields():
    data = {"length": 4.0, "width": 1.8, "wheelbase": 2.5, "rear_overhang": 0.8, "max_steer": 0.5}
    v = VehicleParams.from_mapping(dict(data))
    assert v.min_turning_radius == pytest.approx(2.5 / math.tan(0.5))
    with pytest.raises(SceneFormatError, match="unknown field"):
        VehicleParams.from_mapping({**data, "colour": 1})
    with pytest.raises(SceneFormatError, match="missing field"):
        VehicleParams.from_mapping({"length": 4.0, "width": 1.8})


@pytest.mark.parametrize(
    "field, value",
    [("length", -1.0), ("width", float("nan")), ("rear_overhang", 5.0), ("min_turning_radius", 0.0)],
)
def test_invalid_values_name_the_field(field, value):
    args = dict(length=4.5, width=1.85, wheelbase=2.7, rear_overhang=0.9, min_turning_radius=5.0)
    args[field] = value
    with pytest.raises(SceneFormatError, match=f"vehicle.{field}"):
        VehicleParams(**args)
