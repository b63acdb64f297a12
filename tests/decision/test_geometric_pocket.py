"""The shuffles out of a confined goal pocket (parkmind.decision.geometric.pocket)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from parkmind.decision.geometric import GeometricOptions
from parkmind.decision.geometric.candidates import CandidateBuilder, arc_poses
from parkmind.decision.geometric.pocket import MIN_MOVE, PocketSearch
from parkmind.decision.geometric.reach import Connector, FreeSpace
from parkmind.errors import ConfigError
from parkmind.geometry import clearances
from parkmind.scene.builtin import builtin_scene
from parkmind.scene.pose import wrap_angle

OPTIONS = GeometricOptions()


def _search(name: str, options: GeometricOptions = OPTIONS):
    scene = builtin_scene(name)
    free = FreeSpace(scene, options.sdf_resolution)
    return scene, free, PocketSearch(CandidateBuilder(scene, free, options), options)


@pytest.fixture(scope="module")
def slot():
    scene, free, search = _search("parallel-03")  # a 6.0 m slot for a 4.5 m car
    nodes, exits = search.search(scene.goal.as_array())
    return scene, free, search, nodes, exits


def test_a_tight_parallel_slot_is_a_pocket_and_an_open_bay_is_not():
    scene, _, search = _search("parallel-03")
    assert search.is_pocket(scene.goal.as_array())
    scene, _, search = _search("bay-reverse-01")  # the car drives straight out of the bay
    assert not search.is_pocket(scene.goal.as_array())
    assert search.candidates(scene.goal.as_array()) == []


def test_every_stop_ends_a_constant_curvature_move_of_the_other_gear_clear_of_the_scene(slot):
    scene, _, search, nodes, _ = slot
    for k in range(1, len(nodes), max(1, len(nodes) // 60)):
        pose, parent, gear, depth, note = nodes[k]
        ppose, _, pgear, pdepth, _ = nodes[parent]
        assert depth == pdepth + 1 <= OPTIONS.pocket_depth
        assert gear == -pgear or parent == 0  # a shuffle alternates the gear
        assert note.startswith("forward" if gear > 0 else "reverse")
        # the stop lies on one of the search's arcs out of the parent, at least MIN_MOVE along it
        length = float(note.split()[1])
        assert length >= MIN_MOVE - 1e-9
        hits = []
        for kappa in search.kappas:
            end = arc_poses(ppose, gear, kappa, length, 0.01)[-1]
            hits.append(math.hypot(*(end[:2] - pose[:2])) < 0.01 and abs(wrap_angle(end[2] - pose[2])) < 1e-3)
        assert any(hits), (k, note)
        # driven clear of the scene: the exact footprint clearance keeps the swing margin (SDF tolerance)
        assert clearances(scene, pose[None])[0] >= OPTIONS.swing_margin - 0.02


def test_the_slot_is_left_in_a_few_shuffles_with_ever_larger_heading(slot):
    scene, free, search, nodes, exits = slot
    assert exits, "a 1.33-car-length slot is left within pocket_depth shuffles"
    first = nodes[exits[0]]
    assert first[3] <= 5
    # an exit stop is turned out of the slot, and its exit sweep reaches the exit clearance
    for j in exits[:5]:
        pose, _, gear, _, _ = nodes[j]
        assert abs(wrap_angle(pose[2] - scene.goal.theta)) > math.radians(10.0)
        out = search._exit(pose, -gear)
        assert out is not None
        assert free.clearance(out[0][None])[0] >= OPTIONS.pocket_exit - 1e-9


def test_candidates_are_chains_whose_moves_are_the_ocps_own_guesses(slot):
    scene, free, search, nodes, exits = slot
    cands = search.candidates(scene.goal.as_array())
    assert cands and all(c.source == "pocket" for c in cands)
    tight = [c for c in cands if c.tight]
    assert len(tight) >= 3 and all(c.clearance >= OPTIONS.swing_margin - 0.02 for c in tight)
    # the first chain, driven into the slot (time reversal: each move backwards, in the other
    # gear): every move between two stops is a single-gear Dubins guess that keeps the margin
    j = exits[0]
    chain = []
    while j > 0:
        chain.append(j)
        j = nodes[j][1]
    conn = Connector(free, OPTIONS.radius_factors, OPTIONS.sample_spacing, OPTIONS.hermite)
    poses = [nodes[k][0] for k in chain] + [scene.goal.as_array()]
    for k, (a, b) in enumerate(zip(poses[:-1], poses[1:])):
        gear = -nodes[chain[k]][2]
        r = conn.reach(a, b, gear, OPTIONS.edge_margin)
        assert r.feasible and r.length < 3.0, (k, r)


def test_the_search_is_deterministic_and_can_be_switched_off():
    scene, _, a = _search("parallel-03")
    _, _, b = _search("parallel-03")
    ca, cb = a.candidates(scene.goal.as_array()), b.candidates(scene.goal.as_array())
    assert [c.pose for c in ca] == [c.pose for c in cb]
    off = GeometricOptions(pocket_chains=0)
    scene, _, c = _search("parallel-03", off)
    assert c.candidates(scene.goal.as_array()) == []
    with pytest.raises(ConfigError):
        GeometricOptions(pocket_depth=-1)
    assert np.isfinite([c.clearance for c in ca]).all()


def test_a_slot_too_short_for_single_arcs_is_left_with_two_piece_moves():
    scene, free, search = _search("parallel-04")  # 5.8 m: 1.29 car lengths
    goal = scene.goal.as_array()
    _, exits = search.search(goal)
    assert exits == []  # one arc per move does not get out within pocket_depth shuffles
    nodes, exits = search.search(goal, two_piece=True)
    assert exits and max(nodes[j][3] for j in exits) <= OPTIONS.pocket_depth
    for j in exits[:3]:
        k = j
        while k > 0:
            assert clearances(scene, nodes[k][0][None])[0] >= OPTIONS.swing_margin - 0.02
            k = nodes[k][1]
    cands = search.candidates(goal)  # falls back to the two-piece search by itself
    assert any(c.tight for c in cands) and any(not c.tight for c in cands)
