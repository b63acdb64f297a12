import dataclasses
import math

import pytest

from parkmind.control import ControllerParams, Disturbances
from parkmind.errors import ParkmindError, SceneFormatError


def test_defaults_are_the_papers_settings():
    p = ControllerParams()
    assert p.dt == 0.05
    assert p.cruise_speed == 0.30
    assert p.stanley_gain == 0.8
    assert (p.kp, p.ki, p.kd) == (1.5, 0.1, 0.03)
    assert p.max_accel == 0.64
    assert p.max_steer_rate == 0.70


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        ControllerParams().dt = 0.1  # type: ignore[misc]


def test_from_mapping_rejects_unknown_keys_and_names_them():
    with pytest.raises(SceneFormatError, match=r"unknown field\(s\) \['stanely_gain'\]") as exc:
        ControllerParams.from_mapping({"stanely_gain": 1.0})
    assert isinstance(exc.value, ParkmindError)
    assert "stanley_gain" in str(exc.value)  # the allowed names are listed


def test_from_mapping_round_trip():
    p = ControllerParams(stanley_gain=1.2, substeps=2, speed_feedforward=False)
    assert ControllerParams.from_mapping(p.to_dict()) == p


@pytest.mark.parametrize(
    "field,value",
    [("dt", 0.0), ("cruise_speed", -0.3), ("kp", math.nan), ("substeps", 0), ("substeps", 1.5),
     ("steer_rate_usage", 1.5), ("profile_accel", 1.0), ("min_speed", 0.5), ("speed_feedforward", 1),
     ("stanley_gain", True)],
)  # fmt: skip
def test_invalid_values_name_the_field(field, value):
    with pytest.raises(SceneFormatError, match=f"controller.{field}"):
        ControllerParams(**{field: value})


def test_zero_allowed_for_optional_terms():
    p = ControllerParams(ki=0, kd=0, max_lateral_accel=0)
    assert (p.ki, p.kd, p.max_lateral_accel) == (0.0, 0.0, 0.0)


def test_disturbances_default_is_nominal_and_validated():
    assert Disturbances().is_nominal
    assert not Disturbances(steering_bias=0.01).is_nominal
    assert Disturbances(initial_offset=[0, 0.1, 0]).initial_offset == (0.0, 0.1, 0.0)
    with pytest.raises(SceneFormatError, match="disturbances.accel_noise_std"):
        Disturbances(accel_noise_std=-1.0)
    with pytest.raises(SceneFormatError, match="disturbances.initial_offset"):
        Disturbances(initial_offset=(0.0, 1.0))
    with pytest.raises(SceneFormatError, match="disturbances.seed"):
        Disturbances(seed=-3)
    with pytest.raises(SceneFormatError, match="unknown"):
        Disturbances.from_mapping({"bias": 0.1})
    d = Disturbances(initial_offset_std=(0.1, 0.1, 0.01), seed=5)
    assert Disturbances.from_mapping(d.to_dict()) == d


def test_initial_offset_draw_is_seeded():
    d = Disturbances(initial_offset=(1.0, 0.0, 0.0), initial_offset_std=(0.1, 0.2, 0.05), seed=7)
    a, b = d.draw_initial_offset(d.rng()), d.draw_initial_offset(d.rng())
    assert a == b and a != (1.0, 0.0, 0.0)
    c = dataclasses.replace(d, seed=8)
    assert c.draw_initial_offset(c.rng()) != a
