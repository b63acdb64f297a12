"""2-D A* on the inflated occupancy grid (the Direct OCP reference)."""

import math
import time

import numpy as np
import pytest

from parkmind.planning import grid_astar as ga
from parkmind.planning.grid_astar import OccupancyGrid, grid_astar, shortcut
from parkmind.scene import Scene, vehicle_preset

VEH = vehicle_preset("sedan")


def scene(obstacles, start=(3, 5, 0), goal=(25, 5, 0)):
    return Scene.build(name="g", workspace=[[0, 0], [30, 0], [30, 10], [0, 10]], obstacles=obstacles,
                       start=list(start), goal=list(goal), vehicle=VEH)


def test_open_lot_path_is_nearly_straight():
    res = grid_astar(scene([]))
    assert res.success and res.status == "found"
    assert res.points[0] == pytest.approx([3, 5]) and res.points[-1] == pytest.approx([25, 5])
    assert res.length == pytest.approx(22.0, abs=0.3)


def test_path_keeps_the_half_width_from_obstacles():
    wall = [[14, 0], [15, 0], [15, 7], [14, 7]]  # gap of 3 m above it
    res = grid_astar(scene([wall]))
    assert res.success
    inner = res.points[1:-1]
    # every cell centre on the path is at least half a width from the wall and the boundary
    from shapely.geometry import Point, Polygon
    poly = Polygon(wall)
    d = np.array([poly.distance(Point(p)) for p in inner])
    assert d.min() >= VEH.half_width - 1e-9
    assert inner[:, 1].max() <= 10 - VEH.half_width + 1e-9
    assert res.length > 22.0  # detour over the wall
    assert res.grid.inflation == VEH.half_width


def test_walled_off_goal_has_no_path():
    wall = [[14, 0], [15, 0], [15, 10], [14, 10]]
    res = grid_astar(scene([wall]))
    assert not res.success and res.status == "no_path" and len(res.points) == 0
    assert "not connected" in res.message


def test_too_narrow_gap_for_the_inflated_grid_has_no_path():
    walls = [[[14, 0], [15, 0], [15, 4.2], [14, 4.2]], [[14, 5.8], [15, 5.8], [15, 10], [14, 10]]]  # 1.6 m gap < 1.85 m
    assert grid_astar(scene(walls)).status == "no_path"


def test_start_cell_snaps_to_the_nearest_free_cell():
    s = scene([])
    assert OccupancyGrid.of(s, 0.2, 1.2).free.sum() < OccupancyGrid.of(s, 0.2).free.sum()
    near_wall = Scene.build(name="g", workspace=[[0, 0], [30, 0], [30, 10], [0, 10]], obstacles=[], start=[1.0, 5, 0],
                            goal=[25, 5, 0], vehicle=VEH)
    res = grid_astar(near_wall, inflation=1.5)  # start 1.0 m from the wall: its cell is blocked
    assert res.success and res.points[0] == pytest.approx([1.0, 5.0])
    assert res.points[1][0] == pytest.approx(1.7)  # first free cell centre beyond 1.5 m
    assert math.hypot(*(res.points[1] - res.points[0])) <= 0.75
    assert grid_astar(near_wall, inflation=1.5, snap_radius=0.1).status == "start_blocked"


def test_shortcut_pulls_the_string_and_keeps_lines_free():
    s = scene([[[14, 0], [15, 0], [15, 7], [14, 7]]])
    res = grid_astar(s)
    pts = shortcut(res.grid, res.points)
    assert len(pts) < len(res.points) / 5
    assert pts[0] == pytest.approx(res.points[0]) and pts[-1] == pytest.approx(res.points[-1])
    for a, b in zip(pts[1:-2], pts[2:-1]):
        assert res.grid.line_free(a, b)


def test_deadline_gives_budget_exhausted(monkeypatch):
    monkeypatch.setattr(ga, "DEADLINE_EVERY", 1)
    res = grid_astar(scene([[[14, 0], [15, 0], [15, 7], [14, 7]]]), deadline=time.perf_counter() - 1.0)
    assert not res.success and res.status == "budget_exhausted"


def test_bad_resolution():
    with pytest.raises(ValueError, match="resolution"):
        OccupancyGrid.of(scene([]), 0.0)
