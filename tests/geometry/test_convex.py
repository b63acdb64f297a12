"""Convex decomposition covers polygons exactly (area, union), with convex, disjoint pieces."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon, box
from shapely.ops import unary_union

from parkmind.geometry.convex import convex_decomposition, is_convex_ring, workspace_exterior_pieces

L_SHAPE = Polygon([(0, 0), (4, 0), (4, 1), (1, 1), (1, 3), (0, 3)])
COMB = Polygon([(0, 0), (6, 0), (6, 4), (5, 4), (5, 1), (4, 1), (4, 3), (3, 3), (3, 1), (2, 1), (2, 4), (0, 4)])
STAR = Polygon([(math.cos(a) * r, math.sin(a) * r) for a, r in zip(np.linspace(0, 2 * math.pi, 10, endpoint=False), [2, 0.7] * 5)])
HOLED = box(-2, -2, 6, 5).difference(L_SHAPE)


def assert_exact_cover(poly: Polygon, pieces: list[Polygon]) -> None:
    assert pieces
    for piece in pieces:
        assert piece.is_valid and piece.area > 0
        assert is_convex_ring(np.asarray(piece.exterior.coords[:-1]))
        assert shapely.is_ccw(piece.exterior)
    assert sum(p.area for p in pieces) == pytest.approx(poly.area, rel=1e-12, abs=1e-12)
    assert unary_union(pieces).symmetric_difference(poly).area < 1e-9
    for i in range(len(pieces)):
        for j in range(i + 1, len(pieces)):
            assert pieces[i].intersection(pieces[j]).area < 1e-12


@pytest.mark.parametrize("poly", [L_SHAPE, COMB, STAR, HOLED], ids=["L", "comb", "star", "holed"])
def test_nonconvex_polygons_are_covered_exactly(poly):
    pieces = convex_decomposition(poly)
    assert len(pieces) > 1
    assert_exact_cover(poly, pieces)


def test_convex_polygon_is_one_piece_without_collinear_vertices():
    square = Polygon([(0, 0), (1, 0), (2, 0), (2, 2), (0, 2)])  # (1, 0) is collinear
    (piece,) = convex_decomposition(square)
    assert len(piece.exterior.coords) - 1 == 4
    assert piece.symmetric_difference(square).area == 0.0


def test_l_shape_needs_only_two_pieces():
    assert len(convex_decomposition(L_SHAPE)) == 2  # Hertel-Mehlhorn finds the optimum here


def test_pieces_keep_the_input_vertices():
    verts = {tuple(v) for v in np.asarray(COMB.exterior.coords)}
    for piece in convex_decomposition(COMB):
        assert {tuple(v) for v in np.asarray(piece.exterior.coords)} <= verts


def test_invalid_polygon_is_rejected():
    bowtie = Polygon([(0, 0), (1, 1), (1, 0), (0, 1)])
    with pytest.raises(ValueError, match="invalid"):
        convex_decomposition(bowtie)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.3, 2.0), min_size=5, max_size=12), st.floats(0.0, 1.0))
def test_random_star_polygons_are_covered_exactly(radii, phase):
    angles = phase + np.linspace(0.0, 2.0 * math.pi, len(radii), endpoint=False)
    poly = Polygon([(r * math.cos(a), r * math.sin(a)) for r, a in zip(radii, angles)])
    assert poly.is_valid
    assert_exact_cover(poly, convex_decomposition(poly))


def test_workspace_exterior_pieces_cover_the_padded_box_minus_w():
    pad = 3.0
    pieces = workspace_exterior_pieces(L_SHAPE, pad)
    outer = box(-pad, -pad, 4 + pad, 3 + pad)
    assert_exact_cover(outer.difference(L_SHAPE), [p.polygon for p in pieces])
    for p in pieces:
        assert p.polygon.intersection(L_SHAPE).area < 1e-12
    # every boundary edge is shared (over its full length) by the pieces that name it
    coords = np.asarray(L_SHAPE.exterior.coords)
    for i in range(len(coords) - 1):
        edge = shapely.LineString(coords[i : i + 2])
        owners = [p.polygon for p in pieces if i in p.edges]
        assert owners, f"edge {i} not mapped to any piece"
        covered = sum(shapely.intersection(o.boundary, edge).length for o in owners)
        assert covered == pytest.approx(edge.length)


def test_exterior_pad_must_be_positive():
    with pytest.raises(ValueError):
        workspace_exterior_pieces(L_SHAPE, 0.0)
