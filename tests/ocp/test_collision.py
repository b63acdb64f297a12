"""Separating-hyperplane collision rows: exact full-footprint clearance (bumpers, sides, corners)."""

import math

import numpy as np
import pytest
from shapely.geometry import Polygon
from shapely.ops import unary_union

from parkmind.geometry.footprint import body_corners
from parkmind.ocp.collision import (
    environment_pieces,
    hyperplane_warm_start,
    max_separation,
    sat_separation,
    select_per_knot,
    separation_rows,
)
from parkmind.scene import Scene, vehicle_preset

VEH = vehicle_preset("sedan")
REAR, FRONT, HW = -VEH.rear_overhang, VEH.length - VEH.rear_overhang, VEH.half_width
D_SAFE = 0.05  # [m]
S2 = math.sqrt(0.5)


def body_box(x0, x1, y0, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


# obstacle placed at body-frame gap g from the outline; the footprint's nearest feature is named
PLACEMENTS = {
    "front bumper": lambda g: body_box(FRONT + g, FRONT + g + 1.0, -0.3, 0.3),
    "rear bumper": lambda g: body_box(REAR - g - 1.0, REAR - g, -0.4, 0.2),
    "left side": lambda g: body_box(0.2, 1.2, HW + g, HW + g + 1.0),
    "right side": lambda g: body_box(1.0, 2.5, -HW - g - 1.0, -HW - g),
    "front-left corner": lambda g: body_box(FRONT + g * S2, FRONT + g * S2 + 1, HW + g * S2, HW + g * S2 + 1),
    "rear-right corner": lambda g: body_box(REAR - g * S2 - 1, REAR - g * S2, -HW - g * S2 - 1, -HW - g * S2),
    "triangle tip at bumper": lambda g: np.array([[FRONT + g, 0.1], [FRONT + g + 1.0, -0.6], [FRONT + g + 1.0, 0.8]]),
}


def to_world(pose, pts):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.column_stack([pose[0] + c * pts[:, 0] - s * pts[:, 1], pose[1] + s * pts[:, 0] + c * pts[:, 1]])


POSE = (2.0, -1.0, 0.7)


@pytest.mark.parametrize("where", sorted(PLACEMENTS))
def test_constraint_certifies_exactly_the_true_gap(where):
    for gap in (0.02, 0.05, 0.3):
        verts = to_world(POSE, PLACEMENTS[where](gap))
        assert max_separation(VEH, POSE, verts) == pytest.approx(gap, abs=1e-7)


@pytest.mark.parametrize("where", sorted(PLACEMENTS))
def test_pose_passes_above_and_fails_below_d_safe(where):
    admitted = {gap: max_separation(VEH, POSE, to_world(POSE, PLACEMENTS[where](gap))) >= D_SAFE - 1e-9
                for gap in (D_SAFE - 0.005, D_SAFE, D_SAFE + 0.005)}
    assert admitted == {D_SAFE - 0.005: False, D_SAFE: True, D_SAFE + 0.005: True}


def test_overlap_gives_negative_separation():
    verts = to_world(POSE, PLACEMENTS["front bumper"](-0.2))  # box 0.2 m into the bumper
    assert max_separation(VEH, POSE, verts) == pytest.approx(-0.2, abs=1e-7)


def test_sat_separation_matches_edge_normal_cases():
    corners = to_world(POSE, body_corners(VEH))
    value, angle = sat_separation(corners, to_world(POSE, PLACEMENTS["left side"](0.4)))
    assert value == pytest.approx(0.4)
    # the separating normal points from the obstacle towards the car: the car's -y body axis
    assert math.cos(angle - (POSE[2] - math.pi / 2)) == pytest.approx(1.0)


def test_rows_hold_with_zero_slack_iff_the_gap_reaches_the_margin():
    corners = to_world(POSE, body_corners(VEH))
    verts = to_world(POSE, PLACEMENTS["rear-right corner"](0.08))
    value, phi = sat_separation(corners, verts)
    phi_exact = math.pi / 4 + POSE[2]  # corner-to-corner, obstacle -> car (SAT axes miss it)
    n = np.array([math.cos(phi_exact), math.sin(phi_exact)])
    b = float(np.max(verts @ n))
    rows = np.array(separation_rows(list(map(tuple, corners)), phi_exact, b, 0.0, D_SAFE, list(map(tuple, verts)), lib=np))
    assert np.all(rows >= -1e-12)
    rows = np.array(separation_rows(list(map(tuple, corners)), phi_exact, b, 0.0, 0.09, list(map(tuple, verts)), lib=np))
    assert rows.min() < 0.0
    assert value <= 0.08 + 1e-12  # SAT over edge normals alone is only a lower bound at corners


class _Piece:
    def __init__(self, verts):
        self.vertices = np.asarray(verts)
        self.polygon = Polygon(verts)


def test_warm_start_is_a_valid_certificate_for_separated_pairs():
    corners = to_world(POSE, body_corners(VEH))[None]
    pieces = [[_Piece(to_world(POSE, PLACEMENTS[w](0.3))) for w in sorted(PLACEMENTS)]]
    phi, b, slack = hyperplane_warm_start(corners, pieces, D_SAFE)
    assert np.all(slack == 0.0)
    for j, pc in enumerate(pieces[0]):
        rows = separation_rows(list(map(tuple, corners[0])), phi[0, j], b[0, j], 0.0, D_SAFE, list(map(tuple, pc.vertices)), lib=np)
        assert min(rows) >= -1e-12
    # overlapping: slack = margin + overlap depth along the SAT axis
    pieces = [[_Piece(to_world(POSE, PLACEMENTS["front bumper"](-0.2)))]]
    _, _, slack = hyperplane_warm_start(corners, pieces, D_SAFE)
    assert slack[0, 0] == pytest.approx(0.25)


def _scene():
    return Scene.build(
        name="pieces",
        workspace=[[0, 0], [20, 0], [20, 8], [12, 8], [12, 14], [0, 14]],  # L-shaped, nonconvex
        obstacles=[[[2, 2], [6, 2], [6, 3], [3, 3], [3, 5], [2, 5]], [[14, 3], [16, 3], [16, 5], [14, 5]]],
        start=[6, 10, 0], goal=[14, 6.5, 0], vehicle=VEH,
    )


def test_environment_pieces_map_back_to_obstacles_and_boundary_edges():
    scene = _scene()
    pieces = environment_pieces(scene)
    assert environment_pieces(scene) is pieces  # cached per scene
    for i, obstacle in enumerate(scene.obstacles):
        mine = [p.polygon for p in pieces if p.kind == "obstacle" and p.source == i]
        assert unary_union(mine).symmetric_difference(obstacle).area < 1e-9
    assert len([p for p in pieces if p.kind == "obstacle" and p.source == 0]) == 2  # the L obstacle
    outside = unary_union([p.polygon for p in pieces if p.kind == "boundary"])
    assert outside.intersection(scene.workspace).area < 1e-9
    minx, miny, maxx, maxy = outside.bounds
    pad = VEH.circumradius + 1.0
    assert (minx, miny, maxx, maxy) == pytest.approx((-pad, -pad, 20 + pad, 14 + pad))
    assert {e for p in pieces for e in p.edges} == set(range(6))  # every wall edge is represented
    assert "edges" in next(p for p in pieces if p.kind == "boundary" and p.edges).label


def test_select_per_knot_orders_by_distance_and_respects_the_margin():
    scene = _scene()
    pieces = environment_pieces(scene)
    corners = to_world((10.0, 6.0, 0.0), body_corners(VEH))[None]
    (sel,) = select_per_knot(pieces, corners, 1.5, 0)
    dists = [pieces[i].polygon.distance(Polygon(corners[0])) for i in sel]
    assert dists == sorted(dists) and max(dists) <= 1.5
    kinds = {(pieces[i].kind, pieces[i].source) for i in sel}
    assert ("obstacle", 1) in kinds and ("boundary", -1) in kinds  # the box 0.4 m away, the wall corner
    assert ("obstacle", 0) not in kinds  # 3 m away
    far = [i for i in range(len(pieces)) if i not in sel]
    assert all(pieces[i].polygon.distance(Polygon(corners[0])) > 1.5 for i in far)
