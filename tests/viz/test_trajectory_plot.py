"""Trajectory pictures with a synthetic forward-then-reverse trajectory."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.colors import to_hex
from matplotlib.image import imread

from parkmind.scene.builtin import builtin_scene
from parkmind.scene.pose import Pose
from parkmind.trajectory import Trajectory
from parkmind.viz import motion_direction, render_trajectory, trajectory_png_bytes
from parkmind.viz._draw import COLORS
from parkmind.viz.trajectory_plot import footprint_indices


def forward_then_reverse(scene, n_fwd=21, n_rev=31) -> Trajectory:
    """Drive 3 m forward along the start heading, then reverse 2 m while turning 0.3 rad."""
    p = scene.start
    s1 = np.linspace(0.0, 3.0, n_fwd)
    x1, y1, th1 = p.x + s1 * math.cos(p.theta), p.y + s1 * math.sin(p.theta), np.full(n_fwd, p.theta)
    u = np.linspace(0.0, 1.0, n_rev)[1:]
    th2 = p.theta + 0.3 * u
    s2 = 3.0 - 2.0 * u
    x2, y2 = p.x + s2 * math.cos(p.theta), p.y + s2 * math.sin(p.theta)
    x, y, th = np.r_[x1, x2], np.r_[y1, y2], np.r_[th1, th2]
    k = len(x)
    v = np.r_[np.full(n_fwd, 1.0), np.full(n_rev - 1, -1.0)]
    v[[0, n_fwd - 1, -1]] = 0.0
    z = np.zeros(k)
    return Trajectory(t=np.arange(k) * 0.1, x=x, y=y, theta=th, v=v, delta=z, a=z, steer_rate=z,
                      segment=np.r_[np.zeros(n_fwd, int), np.ones(n_rev - 1, int)])


@pytest.fixture(scope="module")
def scene():
    return builtin_scene("bay-reverse-01")


def test_motion_direction(scene):
    tr = forward_then_reverse(scene)
    d = motion_direction(tr)
    assert d.shape == (len(tr) - 1,)
    assert set(d[:20]) == {1} and set(d[20:]) == {-1}


def test_motion_direction_without_speeds_uses_displacement(scene):
    tr = forward_then_reverse(scene)
    still = Trajectory(t=tr.t, x=tr.x, y=tr.y, theta=tr.theta, v=np.zeros(len(tr)), delta=tr.delta, a=tr.a,
                       steer_rate=tr.steer_rate)
    np.testing.assert_array_equal(motion_direction(still), motion_direction(tr))


def test_footprint_indices_include_ends_and_cusp(scene):
    tr = forward_then_reverse(scene)
    idx = footprint_indices(tr, 7)
    assert idx[0] == 0 and idx[-1] == len(tr) - 1 and 20 in idx
    assert len(footprint_indices(tr, 0)) == 0
    assert 10 <= len(footprint_indices(tr, None)) <= 20
    with pytest.raises(ValueError):
        footprint_indices(tr, -1)


def test_render_trajectory(scene, tmp_path):
    tr = forward_then_reverse(scene)
    anchors = [Pose(tr.x[20], tr.y[20], tr.theta[20]), scene.goal]
    out = tmp_path / "traj.png"
    fig = render_trajectory(scene, tr, anchors=anchors, path=out, footprint_every=5)
    img = imread(out)
    assert max(img.shape[:2]) == 768 and img[..., :3].std() > 0.05
    ax = fig.axes[0]
    lines = [c for c in ax.collections if isinstance(c, LineCollection)]
    colours = {to_hex(c) for lc in lines for c in lc.get_colors()}
    assert {COLORS["forward"], COLORS["reverse"]} <= colours
    polys = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert sum(len(p.get_paths()) for p in polys) >= len(footprint_indices(tr, 5))
    labels = {t.get_text() for t in ax.texts}
    assert {"A0", "A1", "start", "goal"} <= labels
    legend = {t.get_text() for leg in fig.legends for t in leg.get_texts()}
    assert {"forward", "reverse", "anchor Ai"} <= legend
    svg = tmp_path / "traj.svg"
    render_trajectory(scene, tr, path=svg, footprint_every=0)
    assert ">A0<" not in svg.read_text(encoding="utf-8")


def test_trajectory_png_bytes(scene):
    data = trajectory_png_bytes(scene, forward_then_reverse(scene), size_px=400)
    assert data[:4] == b"\x89PNG" and len(data) > 5_000
