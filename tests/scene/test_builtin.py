"""The built-in suite: registry API, validity of every scene, tightness, determinism, generators."""

from __future__ import annotations

import inspect
import math
import random

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from parkmind.errors import UnknownPresetError
from parkmind.geometry.footprint import footprint, footprints
from parkmind.scene import Pose, vehicle_preset
from parkmind.scene.builtin import (
    FAMILIES,
    INSTANCES,
    builtin_names,
    builtin_scene,
    builtin_suite,
    family_of,
)
from parkmind.scene.builtin.clutter import integrate, make_clutter, reference_maneuver

NAMES = builtin_names()
MARGIN = 0.10  # [m] required clearance of start and goal to W's boundary and to every obstacle

# The tightness rules, written out here independently of the generators.
# name -> (lower, upper) in metres, or a callable of the vehicle giving the bounds.
TIGHT = {
    "aisle_width": lambda v: (5.0, 6.5),
    "street_width": lambda v: (5.0, 6.5),
    "bay_width": lambda v: (v.width + 0.3, v.width + 0.9),
    "door_width": lambda v: (v.width + 0.3, v.width + 0.9),
    "lane_width": lambda v: (v.width + 0.3, v.width + 0.9),
    "slot_length": lambda v: (v.length + 0.5, 1.45 * v.length),
    "corridor_width": lambda v: (4.0, 5.5),
    "gap_width": lambda v: (v.width + 0.5, 5.5),
    "clearance": lambda v: (0.15, 0.40),
}


def _coords(poly: Polygon) -> np.ndarray:
    return np.asarray(poly.exterior.coords)


def _geometry(scene) -> tuple:
    return (
        _coords(scene.workspace).tobytes(),
        tuple(_coords(o).tobytes() for o in scene.obstacles),
        tuple(scene.start.as_list()),
        tuple(scene.goal.as_list()),
    )


# -- registry -------------------------------------------------------------------------------------
def test_suite_size_families_and_demo_scene():
    assert len(NAMES) >= 38
    families = {family_of(n) for n in NAMES}
    assert families == set(FAMILIES) and len(families) >= 7
    for family in FAMILIES:
        assert sum(family_of(n) == family for n in NAMES) >= 4, family
    assert "bay-reverse-01" in NAMES  # the README demo scene
    assert NAMES == sorted(NAMES) and len(set(NAMES)) == len(NAMES)


def test_names_families_and_sources_agree():
    for name, scene in zip(NAMES, builtin_suite()):
        family, _ = INSTANCES[name]
        assert scene.name == name
        assert scene.family == family == family_of(name)
        assert name.startswith(family + "-") and name[len(family) + 1 :].isdigit()
        assert scene.source == f"builtin:{name}"
        assert scene.description and "\n" not in scene.description
        assert scene.vehicle == vehicle_preset("sedan")


def test_unknown_name_error_lists_names():
    with pytest.raises(UnknownPresetError) as info:
        builtin_scene("bay-reverse-99")
    message = str(info.value)
    assert "unknown built-in scene 'bay-reverse-99'" in message
    assert "bay-reverse-01" in message and "parallel-03" in message
    assert isinstance(info.value, KeyError)
    with pytest.raises(UnknownPresetError):
        family_of("no-such-scene")


def test_scenes_are_cached_and_suite_is_ordered():
    assert builtin_scene("parallel-02") is builtin_scene("parallel-02")
    assert [s.name for s in builtin_suite()] == NAMES


# -- validity of every scene ----------------------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_scene_is_valid_with_margin(name):
    scene = builtin_scene(name)
    ws = scene.workspace
    assert isinstance(ws, Polygon) and ws.is_valid and not ws.interiors and ws.area > 0
    for obstacle in scene.obstacles:
        assert isinstance(obstacle, Polygon) and obstacle.is_valid and obstacle.area > 0
        assert obstacle.intersects(ws)  # no obstacle lies outside the workspace altogether
    free = scene.free_space
    assert free.geom_type == "Polygon"  # one connected free region
    assert free.convex_hull.area - free.area > 1.0  # W \ O is nonconvex (by more than 1 m^2)
    for label, pose in (("start", scene.start), ("goal", scene.goal)):
        assert scene.pose_violations(pose) == [], label
        fp = footprint(scene.vehicle, pose)
        assert ws.exterior.distance(fp) >= MARGIN, label
        for obstacle in scene.obstacles:
            assert obstacle.distance(fp) >= MARGIN, label
    assert scene.start.distance_to(scene.goal) > 1.0 or scene.start.heading_error(scene.goal) > 1.0
    assert all(isinstance(v, (int, float)) and math.isfinite(v) for v in scene.params.values())


def test_workspace_is_nonconvex_where_the_family_calls_for_it():
    walls = {"bay-reverse", "angled", "garage", "dead-end", "aisle-exit", "l-corridor", "clutter"}
    for scene in builtin_suite():
        if scene.family in walls and scene.params.get("pocket_depth", 1.0) > 0:
            assert scene.workspace.convex_hull.area - scene.workspace.area > 1.0, scene.name


# -- tightness --------------------------------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_tightness_ranges(name):
    scene = builtin_scene(name)
    tight = [key for key in scene.params if key in TIGHT]
    assert tight, f"{name} has no tightness parameter"
    for key in tight:
        lo, hi = TIGHT[key](scene.vehicle)
        assert lo - 1e-9 <= scene.params[key] <= hi + 1e-9, (key, scene.params[key], lo, hi)


def test_each_family_spans_a_range_of_its_tight_parameter():
    for family in FAMILIES:
        scenes = [s for s in builtin_suite() if s.family == family]
        spans = {
            key: max(s.params[key] for s in scenes) - min(s.params[key] for s in scenes)
            for key in TIGHT
            if all(key in s.params for s in scenes)
        }
        assert spans and max(spans.values()) >= 0.25, (family, spans)


# -- generators -----------------------------------------------------------------------------------
@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_generator_defaults_documented_and_params_reproduce_the_scene(family):
    make = FAMILIES[family]
    assert make.__name__ == "make_" + family.replace("-", "_") and make.__doc__
    signature = inspect.signature(make)
    for p in signature.parameters.values():
        assert p.kind is inspect.Parameter.KEYWORD_ONLY and p.default is not inspect.Parameter.empty, p.name
    default = make()
    assert default.family == family
    assert set(default.params) == set(signature.parameters) - {"vehicle", "name"}
    for name in (n for n in NAMES if family_of(n) == family):
        scene = builtin_scene(name)
        again = make(**dict(scene.params), name=name)
        assert _geometry(again) == _geometry(scene)  # same params -> identical geometry


def test_generators_are_deterministic():
    for make in FAMILIES.values():
        assert _geometry(make()) == _geometry(make())
    assert _geometry(make_clutter(seed=7)) == _geometry(make_clutter(seed=7))
    assert _geometry(make_clutter(seed=7)) != _geometry(make_clutter(seed=8))


def _width_at(poly: Polygon, y: float) -> float:
    """Length of the horizontal chord of ``poly`` at height ``y``."""
    x0, _, x1, _ = poly.bounds
    return poly.intersection(shapely.LineString([(x0 - 1, y), (x1 + 1, y)])).length


def _height_at(poly: Polygon, x: float) -> float:
    _, y0, _, y1 = poly.bounds
    return poly.intersection(shapely.LineString([(x, y0 - 1), (x, y1 + 1)])).length


def test_bay_reverse_parameters_move_the_geometry():
    from parkmind.scene.builtin.bay_reverse import make_bay_reverse

    wide, narrow = make_bay_reverse(aisle_width=6.5), make_bay_reverse(aisle_width=5.0)
    assert wide.workspace.bounds[3] == pytest.approx(6.5) and narrow.workspace.bounds[3] == pytest.approx(5.0)
    assert _height_at(wide.workspace, -12.0) - _height_at(narrow.workspace, -12.0) == pytest.approx(1.5)
    for b, off in ((2.75, 0.0), (2.5, 0.0), (2.5, 0.15)):
        scene = make_bay_reverse(bay_width=b, neighbour_offset=off)
        left, right = scene.obstacles[1], scene.obstacles[2]  # the cars next to the target bay
        assert left.distance(right) == pytest.approx(2 * b - 1.85 - 2 * off)
        fp = footprint(scene.vehicle, scene.goal)
        assert left.distance(fp) == pytest.approx(right.distance(fp)) == pytest.approx(b - 1.85 - off)


def test_parallel_slot_length_is_the_bumper_gap():
    from parkmind.scene.builtin.parallel import make_parallel

    for slot in (5.9, 6.3, 6.5):
        scene = make_parallel(slot_length=slot, street_width=5.5)
        rear, front = scene.obstacles[1], scene.obstacles[2]
        assert rear.distance(front) == pytest.approx(slot)
        assert scene.workspace.bounds[3] == pytest.approx(5.5)
        fp = footprint(scene.vehicle, scene.goal)
        assert fp.distance(rear) == pytest.approx(fp.distance(front)) == pytest.approx(0.5 * (slot - 4.5))


def test_garage_door_width_and_mode():
    from parkmind.scene.builtin.garage import FRONT_WALL, make_garage

    for door, dl in ((2.5, 0.0), (2.75, 2.0)):
        scene = make_garage(door_width=door, driveway_length=dl)
        assert _width_at(scene.workspace, -dl - 0.5 * FRONT_WALL) == pytest.approx(door)
        assert scene.goal.theta == pytest.approx(-0.5 * math.pi)
    assert make_garage(back_in=1.0).goal.theta == pytest.approx(0.5 * math.pi)


def test_angled_bay_angle_sets_the_goal_heading():
    from parkmind.scene.builtin.angled import make_angled

    for degrees in (45, 60, 75):
        a = math.radians(degrees)
        assert make_angled(bay_angle=a).goal.theta == pytest.approx(-a)
        assert make_angled(bay_angle=a, back_in=1.0).goal.theta == pytest.approx(a)
        scene = make_angled(bay_angle=a, bay_width=2.6)
        left, right = scene.obstacles[1], scene.obstacles[2]  # neighbours at i = -1, +1
        # their centre lines are two bay widths apart, measured across the bay axis
        d = np.subtract(right.centroid.coords[0], left.centroid.coords[0])
        assert abs(d[0] * math.sin(a) + d[1] * math.cos(a)) == pytest.approx(2 * 2.6)
        assert d[1] == pytest.approx(0.0)
    with pytest.raises(ValueError, match="bay_angle"):
        make_angled(bay_angle=math.pi / 2)


def test_corridor_widths_and_partition_gap():
    from parkmind.scene.builtin.aisle_exit import PARTITION_X, make_aisle_exit
    from parkmind.scene.builtin.dead_end import make_dead_end
    from parkmind.scene.builtin.l_corridor import make_l_corridor

    for cw, aw in ((4.0, 5.0), (5.5, 5.5)):
        scene = make_l_corridor(corridor_width=cw, aisle_width=aw)
        assert _height_at(scene.workspace, -6.0) == pytest.approx(cw)  # leg 1
        assert _width_at(scene.workspace, cw + 1.0) == pytest.approx(aw)  # leg 2 below the bays
        assert _height_at(make_dead_end(corridor_width=cw).workspace, -14.0) == pytest.approx(cw)
    no_recess, recess = make_dead_end(pocket_depth=0.0), make_dead_end(pocket_depth=5.0)
    assert recess.workspace.area - no_recess.workspace.area == pytest.approx(5.0 * 3.2)
    for gap in (2.6, 3.5):
        scene = make_aisle_exit(gap_width=gap)
        assert _height_at(scene.free_space, PARTITION_X + 0.1) == pytest.approx(gap)


def test_other_vehicle_moves_the_poses_not_the_layout():
    from parkmind.scene.builtin.bay_reverse import make_bay_reverse

    sedan = make_bay_reverse()
    tpcap = make_bay_reverse(vehicle=vehicle_preset("tpcap"))
    assert _geometry(sedan)[:2] == _geometry(tpcap)[:2]
    # the goal keeps the rear bumper 0.30 m from the back wall
    for scene in (sedan, tpcap):
        back = scene.goal.y - scene.vehicle.rear_overhang
        assert back == pytest.approx(-5.0 + 0.30)


# -- clutter: the reference maneuver certifies solvability ----------------------------------------
@pytest.mark.parametrize("name", [n for n in NAMES if family_of(n) == "clutter"])
def test_clutter_reference_maneuver_is_collision_free(name):
    scene = builtin_scene(name)
    rng = random.Random(int(scene.params["seed"]))
    variant, segments = reference_maneuver(rng, scene.vehicle)
    assert sum(a[0] != b[0] for a, b in zip(segments, segments[1:])) >= 1  # multi-point
    assert all(abs(k) <= scene.vehicle.max_curvature for _, k, _ in segments)
    start = np.array(scene.start.as_list())
    local = integrate(Pose(0.0, 0.0, 0.0), segments, step=0.02)
    poses = local + (start - local[0]) * np.array([1.0, 1.0, 0.0])  # the generator translates only
    assert np.allclose(poses[-1], scene.goal.as_array())
    fps = footprints(scene.vehicle, poses)
    assert shapely.contains(scene.workspace, fps).all()
    gaps = shapely.distance(scene.obstacle_union, fps)
    assert gaps.min() >= scene.params["clearance"] - 1e-6
    assert gaps.min() <= scene.params["clearance"] + 0.15 + 0.05  # clutter hugs the maneuver
    assert len(scene.obstacles) >= 0.6 * scene.params["n_obstacles"]


def test_clutter_clearance_parameter_keeps_obstacles_off_the_maneuver():
    tight, loose = make_clutter(seed=3, clearance=0.15), make_clutter(seed=3, clearance=0.40)
    for scene in (tight, loose):
        rng = random.Random(3)
        _, segments = reference_maneuver(rng, scene.vehicle)
        local = integrate(Pose(0.0, 0.0, 0.0), segments, step=0.05)
        poses = local + (np.array(scene.start.as_list()) - local[0]) * np.array([1.0, 1.0, 0.0])
        gap = shapely.distance(scene.obstacle_union, footprints(scene.vehicle, poses)).min()
        assert scene.params["clearance"] - 1e-6 <= gap <= scene.params["clearance"] + 0.2
