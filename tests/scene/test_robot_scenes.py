"""The robot suite (scene.builtin.robot): geometry of the tasks and their feasibility certificates."""

import math

import pytest

from parkmind.bench.certify import ROBOT_CERTIFICATE_DIR, certificate_path, check_certificate, load_certificate
from parkmind.bench.suite import resolve_suite
from parkmind.scene.builtin import ROBOT_FAMILIES, builtin_names, builtin_scene, robot_names

NAMES = robot_names()


def test_robot_suite_has_the_paper_task_and_three_more_kinds():
    assert "robot-partition" in NAMES
    assert {builtin_scene(n).family for n in NAMES} == set(ROBOT_FAMILIES) and len(ROBOT_FAMILIES) >= 4
    assert not set(NAMES) & set(builtin_names())  # the car's suite (Table I) is unchanged
    assert [e.id for e in resolve_suite("builtin:robot")] == NAMES
    assert [e.id for e in resolve_suite("builtin:robot-dock")] == [n for n in NAMES if n.startswith("robot-dock")]


@pytest.mark.parametrize("name", NAMES)
def test_robot_scene_is_for_the_robot(name):
    scene = builtin_scene(name)
    assert scene.vehicle.kinematics == "diffdrive" and scene.vehicle.turns_in_place
    assert not scene.pose_violations(scene.start) and not scene.pose_violations(scene.goal)


def test_partition_start_cannot_turn_in_its_aisle():
    scene = builtin_scene("robot-partition")
    diagonal = 2.0 * scene.vehicle.circumradius
    assert scene.params["aisle_width"] < diagonal + 2 * 0.05  # no turning with d_safe = 0.05 m: it must leave the aisle first
    assert abs(scene.start.theta - math.pi / 2) < 1e-12 and abs(scene.goal.theta + math.pi / 2) < 1e-12


@pytest.mark.parametrize("name", NAMES)
def test_robot_scene_has_a_valid_certificate(name):
    path = certificate_path(name)
    assert path.parent == ROBOT_CERTIFICATE_DIR
    if not path.is_file():
        pytest.fail(f"no certificate: run `parkmind scenes certify {name}`")
    cert = load_certificate(name)
    verdict = check_certificate(builtin_scene(name), cert)
    assert verdict.ok, verdict.problems
    assert cert["tier"] == "geometric-ocp" and cert["trajectory"]["kinematics"] == "diffdrive"
