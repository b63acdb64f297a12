"""The holonomic (2-D Dijkstra) heuristic and the state lattice."""

import math

import numpy as np
import pytest

from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset
from parkmind.search.grid import HolonomicHeuristic, StateGrid, inscribed_radius


def box_scene(obstacles=()):
    return Scene.build(name="box", workspace=[[0, 0], [30, 0], [30, 20], [0, 20]], obstacles=list(obstacles),
                       start=[5.0, 10.0, 0.0], goal=[25.0, 10.0, 0.0], vehicle=vehicle_preset("sedan"))


def test_inscribed_radius_of_the_sedan():
    assert inscribed_radius(box_scene()) == pytest.approx(0.90)  # rear overhang < half width


def test_open_scene_is_close_to_euclidean():
    scene = box_scene()
    h = HolonomicHeuristic(scene, scene.goal, 0.25)
    rng = np.random.default_rng(0)
    x, y = rng.uniform(2, 28, 300), rng.uniform(2, 18, 300)
    d = np.hypot(x - 25.0, y - 10.0)
    v = h(x, y)
    assert np.all(v <= 1.0825 * d + 0.5)  # octile metric: at most 8.2 % above Euclidean
    assert np.all(v >= d - 0.75)  # minus the cell offsets
    assert h(np.array([25.0]), np.array([10.0]))[0] == 0.0
    assert math.isinf(h(np.array([-1.0]), np.array([10.0]))[0])


def test_wall_forces_a_detour_and_a_closed_wall_disconnects():
    wall = [[14, 0], [16, 0], [16, 17], [14, 17]]
    scene = box_scene([wall])
    h = HolonomicHeuristic(scene, scene.goal, 0.25)
    v = h(np.array([5.0]), np.array([10.0]))[0]
    detour = math.hypot(15 - 5, 17.9 - 10) + math.hypot(25 - 15, 17.9 - 10)
    assert v > 1.3 * 20.0 and v == pytest.approx(detour, rel=0.1)
    closed = box_scene([[[14, 0], [16, 0], [16, 20], [14, 20]]])
    hc = HolonomicHeuristic(closed, closed.goal, 0.25)
    assert math.isinf(hc(np.array([5.0]), np.array([10.0]))[0])


def test_gap_narrower_than_the_inscribed_disc_blocks_but_a_wider_one_does_not():
    def with_gap(width):
        lo, hi = 10.0 - width / 2, 10.0 + width / 2
        return box_scene([[[14, 0], [16, 0], [16, lo], [14, lo]], [[14, hi], [16, hi], [16, 20], [14, 20]]])

    narrow = with_gap(1.4)  # < 2 * 0.9 - cell diagonal: no reference point fits, not even a disc
    assert math.isinf(HolonomicHeuristic(narrow, narrow.goal, 0.25)(np.array([5.0]), np.array([10.0]))[0])
    wide = with_gap(1.95)  # the car (1.85 m) fits: must not be pruned
    assert math.isfinite(HolonomicHeuristic(wide, wide.goal, 0.25)(np.array([5.0]), np.array([10.0]))[0])


def test_state_grid_keys():
    grid = StateGrid(box_scene(), 0.5, 72)
    poses = np.array([[1.1, 1.1, 0.01], [1.1, 1.1, 0.01 + 2 * math.pi], [1.3, 1.2, 0.02], [1.1, 1.1, 0.2],
                      [-1.0, 1.0, 0.0]])
    k = grid.keys(poses)
    assert k[0] == k[1] == k[2]  # same cell, heading wrapped
    assert k[3] != k[0]
    assert k[4] == -1
