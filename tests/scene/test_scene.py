"""Scene.build validation, local frame, derived geometry and pose basics."""

from __future__ import annotations

import math

import pytest

from parkmind.errors import CollisionError, SceneFormatError
from parkmind.scene import Pose, Scene, vehicle_preset, wrap_angle

SEDAN = vehicle_preset("sedan")
SQUARE = [[0, 0], [20, 0], [20, 10], [0, 10]]


def build(**kw):
    args = dict(name="t", workspace=SQUARE, obstacles=[[[8, 0], [12, 0], [12, 3], [8, 3]]],
                start=[2.0, 6.0, 0.0], goal=[14.0, 6.0, 0.0], vehicle=SEDAN)
    args.update(kw)
    return Scene.build(**args)


def test_derived_geometry_and_violations():
    scene = build()
    assert scene.free_space.area == pytest.approx(200.0 - 12.0)
    assert scene.pose_violations(scene.start) == []
    assert any("obstacles[0]" in p for p in scene.pose_violations(Pose(8.0, 2.0, 0.0)))
    assert any("leaves the workspace" in p for p in scene.pose_violations(Pose(18.0, 5.0, 0.0)))


def test_far_scene_gets_an_integer_local_origin():
    off = (123456.7, -98765.4)
    shift = lambda pts: [[x + off[0], y + off[1]] for x, y in pts]  # noqa: E731
    scene = build(workspace=shift(SQUARE), obstacles=[shift([[8, 0], [12, 0], [12, 3], [8, 3]])],
                  start=[2.0 + off[0], 6.0 + off[1], 0.0], goal=[14.0 + off[0], 6.0 + off[1], 0.0])
    assert scene.origin == (math.floor(off[0]), math.floor(off[1]))
    assert max(abs(c) for c in scene.workspace.bounds) < 25.0
    world = scene.to_world(scene.start)
    assert (world.x, world.y) == pytest.approx((2.0 + off[0], 6.0 + off[1]))
    assert scene.to_local(world) == scene.start


def test_start_in_collision_is_reported_with_source():
    with pytest.raises(CollisionError, match=r"here.json: start pose .* obstacles\[0\]"):
        build(start=[8.0, 2.0, 0.0], source="here.json")
    assert build(start=[8.0, 2.0, 0.0], check=False).start == Pose(8.0, 2.0, 0.0)


@pytest.mark.parametrize(
    "obstacle, message",
    [
        ([[0, 0], [2, 2], [2, 0], [0, 2]], "not a simple polygon"),
        ([[0, 0], [1, 0]], "at least 3 vertices"),
        ([[0, 0], [1, float("nan")], [1, 1]], "not finite"),
        ([[0, 0], [1, 1], [2, 2]], "zero area"),
    ],
)
def test_bad_polygons_name_the_field(obstacle, message):
    with pytest.raises(SceneFormatError, match=rf"field 'obstacles\[0\]'.*{message}"):
        build(obstacles=[obstacle])


def test_closed_ring_is_accepted_and_pose_helpers():
    scene = build(workspace=SQUARE + [SQUARE[0]])
    assert len(scene.workspace.exterior.coords) == 5
    assert wrap_angle(3 * math.pi) == pytest.approx(-math.pi)
    assert Pose(0, 0, 0.1).heading_error(Pose(0, 0, 2 * math.pi - 0.1)) == pytest.approx(0.2)
    with pytest.raises(ValueError):
        Pose(float("nan"), 0.0, 0.0)
