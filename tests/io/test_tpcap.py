"""TPCAP case CSV: the 12 public cases, malformed-input table, derived workspace."""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest
from shapely.geometry import Point, box

from parkmind.errors import CollisionError, SceneFormatError
from parkmind.io import WORKSPACE_MARGIN, load_scene, parse_tpcap, read_tpcap_csv, scene_from_dict, scene_to_dict
from parkmind.scene.vehicle import TPCAP


def _tpcap_dir() -> Path | None:
    """The shared TPCAP cases: $PARKMIND_TPCAP_DIR, else shared/data/tpcap next to any ancestor
    of this file (the repo root's sibling ../shared in a checkout and in CI)."""
    env = os.environ.get("PARKMIND_TPCAP_DIR")
    candidates = [Path(env)] if env else []
    candidates += [p / "shared" / "data" / "tpcap" for p in Path(__file__).resolve().parents]
    return next((c for c in candidates if (c / "Case1.csv").is_file()), None)


TPCAP_DIR = _tpcap_dir()
needs_cases = pytest.mark.skipif(
    TPCAP_DIR is None, reason="TPCAP cases not found (expected ../shared/data/tpcap next to the repo root)"
)


def raw_values(path: Path) -> list[float]:
    return [float(t) for t in path.read_text().strip().split(",")]


@needs_cases
@pytest.mark.parametrize("number", range(1, 13))
def test_public_case_loads_with_start_and_goal_free(number):
    path = TPCAP_DIR / f"Case{number}.csv"
    scene = load_scene(path)
    v = raw_values(path)
    m = int(v[6])
    assert scene.name == f"Case{number}" and scene.family == "tpcap" and scene.vehicle == TPCAP
    assert len(scene.obstacles) == m
    assert scene.origin == (0.0, 0.0)  # TPCAP cases lie within tens of metres of the origin
    assert scene.start.as_list() == v[0:3] and scene.goal.as_list() == v[3:6]
    assert scene.pose_violations(scene.start) == [] and scene.pose_violations(scene.goal) == []
    # vertex order (and nonconvexity) is kept: obstacle i is the i-th obstacle of the file
    counts, flat = [int(c) for c in v[7 : 7 + m]], v[7 + m :]
    k = 0
    for obstacle, n in zip(scene.obstacles, counts):
        expected = [[flat[k + 2 * j], flat[k + 2 * j + 1]] for j in range(n)]
        assert [list(c) for c in obstacle.exterior.coords[:-1]] == expected
        k += 2 * n
    # the derived workspace contains the organisers' demo region (reference points +- 8 m) ...
    xs, ys = (v[0], v[3]), (v[1], v[4])
    demo = box(min(xs) - 8.0, min(ys) - 8.0, max(xs) + 8.0, max(ys) + 8.0)
    assert scene.workspace.contains(demo)
    # ... and start and goal lie in the same connected piece of W \ O
    pieces = list(getattr(scene.free_space, "geoms", [scene.free_space]))
    piece = [i for i, g in enumerate(pieces) if g.contains(Point(scene.start.x, scene.start.y))]
    assert piece and pieces[piece[0]].contains(Point(scene.goal.x, scene.goal.y))


@needs_cases
def test_public_case_json_round_trip():
    scene = read_tpcap_csv(TPCAP_DIR / "Case10.csv")
    data = scene_to_dict(scene)
    assert data["vehicle"] == "tpcap" and data["params"] == {"workspace_margin": WORKSPACE_MARGIN}
    again = scene_from_dict(data)
    assert scene_to_dict(again) == data
    assert again.free_space.symmetric_difference(scene.free_space).area == 0.0


def test_workspace_is_footprint_box_plus_margin():
    scene = parse_tpcap("0,0,0, 20,5,1.5707963267948966, 0")
    assert scene.obstacles == ()
    x0, y0, x1, y1 = scene.workspace.bounds
    hw = TPCAP.width / 2
    # start footprint: x in [-0.929, 3.76], y in [-hw, hw]; goal (pointing up): x in [20-hw, 20+hw]
    assert math.isclose(x0, -TPCAP.rear_overhang - WORKSPACE_MARGIN, abs_tol=1e-12)
    assert math.isclose(x1, 20.0 + hw + WORKSPACE_MARGIN, abs_tol=1e-12)
    assert math.isclose(y0, -hw - WORKSPACE_MARGIN, abs_tol=1e-12)
    assert math.isclose(y1, 5.0 + TPCAP.length - TPCAP.rear_overhang + WORKSPACE_MARGIN, abs_tol=1e-9)
    assert scene.workspace.exterior.is_ccw


NONCONVEX = "0,0,0, 12,0,0, 2, 6,4, " + ",".join(
    str(c) for c in [4, 3, 9, 3, 9, 8, 7, 8, 7, 5, 4, 5] + [-3, -5, 15, -5, 15, -3, -3, -3]
)


def test_nonconvex_obstacle_and_separators():
    scene = parse_tpcap(NONCONVEX, name="u")
    assert [list(c) for c in scene.obstacles[0].exterior.coords[:-1]] == [
        [4, 3], [9, 3], [9, 8], [7, 8], [7, 5], [4, 5]
    ]
    assert not scene.obstacles[0].equals(scene.obstacles[0].convex_hull)
    column = "\r\n".join(NONCONVEX.replace(" ", "").split(",")) + "\r\n"  # a column vector, CRLF
    assert scene_to_dict(parse_tpcap(column, name="u")) == scene_to_dict(scene)
    assert scene_to_dict(parse_tpcap(NONCONVEX + ",\n", name="u")) == scene_to_dict(scene)  # trailing comma


HEAD = "0,0,0, 12,0,0"
BOX = "4,3, 9,3, 9,5, 4,5"
CSV_CASES = [
    # (id, content, exception, substrings)
    ("empty", "", SceneFormatError, ["is empty"]),
    ("blank-lines", "\n\n  \n", SceneFormatError, ["is empty"]),
    ("too-short", "1,2,3", SceneFormatError, ["only 3 value(s)", "7"]),
    ("non-numeric-pose", "0,abc,0, 12,0,0, 0", SceneFormatError, ["'y0'", "value #2", "'abc'", "not a number"]),
    ("nan-pose", "0,0,nan, 12,0,0, 0", SceneFormatError, ["'theta0'", "not finite"]),
    ("inf-pose", "0,0,0, inf,0,0, 0", SceneFormatError, ["'xf'", "not finite"]),
    ("empty-token", "0,,0, 12,0,0, 0", SceneFormatError, ["'y0'", "empty"]),
    ("negative-count", f"{HEAD}, -1, 4, {BOX}", SceneFormatError, ["obstacle count m", ">= 0", "'-1'"]),
    ("fractional-count", f"{HEAD}, 1.5, 4, {BOX}", SceneFormatError, ["obstacle count m", "integer"]),
    ("count-exceeds-values", f"{HEAD}, 9, 4, 4", SceneFormatError, ["obstacle count m", "declares 9 obstacles"]),
    ("zero-count-extra-values", f"{HEAD}, 0, {BOX}", SceneFormatError,
     ["obstacle count m", "too many", "no obstacles (m = 0)", "8 value(s) follow"]),
    ("vertex-count-2", f"{HEAD}, 1, 2, 4,3, 9,3", SceneFormatError, ["'vertex_counts[0]'", ">= 3", "value #8"]),
    ("vertex-count-text", f"{HEAD}, 2, 4, x, {BOX}", SceneFormatError, ["'vertex_counts[1]'", "not a number"]),
    ("too-few-vertices", f"{HEAD}, 1, 4, 4,3, 9,3, 9,5", SceneFormatError, ["too few", "8 numbers", "6 follow"]),
    ("too-many-vertices", f"{HEAD}, 1, 4, {BOX}, 1,1", SceneFormatError, ["too many", "10 follow"]),
    ("vertex-not-number", f"{HEAD}, 1, 4, 4,3, 9,y, 9,5, 4,5", SceneFormatError,
     ["'obstacles[0]'", "vertex 1 y", "not a number"]),
    ("vertex-nan", f"{HEAD}, 2, 4, 4, {BOX}, 1,1, 2,1, 2,2, NaN,2", SceneFormatError,
     ["'obstacles[1]'", "vertex 3 x", "not finite"]),
    ("self-intersecting", f"{HEAD}, 2, 4, 4, {BOX}, 4,-3, 9,-5, 9,-3, 4,-6", SceneFormatError,
     ["'obstacles[1]'", "not a simple polygon"]),
    ("degenerate", f"{HEAD}, 1, 3, 4,3, 5,4, 6,5", SceneFormatError, ["'obstacles[0]'", "zero area"]),
    ("start-in-collision", f"{HEAD}, 1, 4, 1,-1, 3,-1, 3,1, 1,1", CollisionError, ["start pose", "obstacles[0]"]),
    ("goal-in-collision", f"{HEAD}, 1, 4, 11,-1, 13,-1, 13,1, 11,1", CollisionError, ["goal pose", "obstacles[0]"]),
]


@pytest.mark.parametrize(("content", "exc_type", "needles"), [c[1:] for c in CSV_CASES], ids=[c[0] for c in CSV_CASES])
def test_malformed_tpcap(tmp_path, content, exc_type, needles):
    path = tmp_path / "bad-case.csv"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(exc_type) as info:
        load_scene(path)
    message = str(info.value)
    for needle in ["bad-case.csv", *needles]:
        assert needle in message, f"{needle!r} not in {message!r}"


def test_valid_synthetic_case_loads(tmp_path):
    path = tmp_path / "Mine.CSV"  # suffix match ignores case
    path.write_text(f"{HEAD}, 1, 4, {BOX}\n", encoding="utf-8")
    scene = load_scene(path)
    assert scene.name == "Mine" and len(scene.obstacles) == 1 and scene.source == str(path)
