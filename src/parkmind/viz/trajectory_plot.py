"""Trajectory pictures: the scene plus the reference-point path coloured by driving direction
(forward blue, reverse purple, as in the paper's Fig. 6), sampled footprints and numbered anchors.

Anchors are labelled ``A0, A1, ...`` in list order, i.e. by plan segment index (0-based, like
the obstacle numbers).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure

from parkmind.geometry.footprint import footprint_corners
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.viz import _draw
from parkmind.viz.scene_plot import SCENE_LEGEND, draw_scene

FOOTPRINTS_AUTO = 16  # sampled footprints when footprint_every is None (cusps are always added)
V_EPS = 1e-6  # [m/s] |v| below this counts as standing
STEP_EPS = 1e-9  # [m] displacement below this counts as no translation


def motion_direction(trajectory: Trajectory) -> np.ndarray:
    """Direction of each interval k -> k+1: +1 forward, -1 reverse, 0 no translation
    (standing or turning in place). ``(K-1,)`` ints.

    The sign of ``v[k] + v[k+1]`` decides; where both speeds vanish the displacement projected
    on the heading does (a trajectory whose ``v`` was not filled in still gets its colours).
    """
    v = np.asarray(trajectory.v, dtype=float)
    if len(v) < 2:
        return np.zeros(0, dtype=int)
    vs = v[:-1] + v[1:]
    dx, dy = np.diff(trajectory.x), np.diff(trajectory.y)
    proj = dx * np.cos(trajectory.theta[:-1]) + dy * np.sin(trajectory.theta[:-1])
    by_v = np.where(np.abs(vs) > V_EPS, np.sign(vs), 0.0)
    by_step = np.where(np.abs(proj) > STEP_EPS, np.sign(proj), 0.0)
    return np.where(by_v != 0.0, by_v, by_step).astype(int)


def footprint_indices(trajectory: Trajectory, footprint_every: int | None) -> np.ndarray:
    """Knots whose footprint is drawn: every ``footprint_every``-th knot (``None``: about
    ``FOOTPRINTS_AUTO`` evenly spaced, ``0``: none), plus the first and last knot and the cusps
    (knots where the driving direction changes)."""
    k = len(trajectory)
    if k == 0 or footprint_every == 0:
        return np.zeros(0, dtype=int)
    if footprint_every is None:
        footprint_every = max(1, int(np.ceil((k - 1) / FOOTPRINTS_AUTO)))
    if footprint_every < 0:
        raise ValueError(f"footprint_every must be >= 0 or None, got {footprint_every}")
    idx = set(range(0, k, footprint_every)) | {k - 1}
    d = motion_direction(trajectory)
    moving = np.flatnonzero(d != 0)
    for a, b in zip(moving[:-1], moving[1:]):
        if d[a] != d[b]:
            idx.add(int(b))  # first knot of the new direction
    return np.array(sorted(idx), dtype=int)


def draw_trajectory(
    ax,
    scene: Scene,
    trajectory: Trajectory,
    *,
    anchors: Sequence[Pose] | None = None,
    footprint_every: int | None = None,
) -> None:
    """Draw the path, sampled footprints and anchors into ``ax`` (scene already drawn)."""
    d = motion_direction(trajectory)
    colors = {1: _draw.COLORS["forward"], -1: _draw.COLORS["reverse"], 0: _draw.COLORS["grid_major"]}
    if len(d):
        pts = np.column_stack([trajectory.x, trajectory.y])
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        ax.add_collection(
            LineCollection(segs, colors=[colors[int(s)] for s in d], linewidths=2.5, zorder=6, capstyle="round")
        )
    idx = footprint_indices(trajectory, footprint_every)
    if len(idx):
        corners = footprint_corners(scene.vehicle, trajectory.poses[idx])
        knot_dir = np.concatenate([d, d[-1:]]) if len(d) else np.zeros(1, dtype=int)
        edge = [colors[int(knot_dir[i])] for i in idx]
        ax.add_collection(
            PolyCollection(corners, facecolors="none", edgecolors=edge, linewidths=0.9, alpha=0.7, zorder=4.5)
        )
    for i, anchor in enumerate(anchors or ()):
        _draw.draw_pose(
            ax,
            scene,
            anchor,
            color=_draw.COLORS["anchor"],
            label=f"A{i}",
            linestyle=":",
            fill_alpha=0.0,
            linewidth=1.8,
            zorder=5.5,
        )


def render_trajectory(
    scene: Scene,
    trajectory: Trajectory,
    *,
    anchors: Sequence[Pose] | None = None,
    path: str | Path | None = None,
    footprint_every: int | None = None,
    size_px: int = 768,
    show_grid: bool = True,
    title: str | None = None,
    ax=None,
) -> Figure:
    """Picture of ``scene`` with ``trajectory`` (local frame); returns the Figure.

    ``anchors`` are plan anchors (local-frame :class:`Pose`), drawn as dotted orange footprints
    labelled ``A0, A1, ...``. ``footprint_every`` samples footprints every that many knots
    (``None``: about 16, ``0``: none; cusps always shown). ``path``, ``size_px`` and ``ax`` as in
    :func:`parkmind.viz.render_scene`.
    """
    own = ax is None
    if own:
        fig = _draw.new_figure(*_draw.figure_size_px(scene, size_px))
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    draw_scene(ax, scene, show_grid=show_grid, title=title)
    draw_trajectory(ax, scene, trajectory, anchors=anchors, footprint_every=footprint_every)
    if own:
        entries = SCENE_LEGEND[2:] + [
            ("line", _draw.COLORS["forward"], "forward"),
            ("line", _draw.COLORS["reverse"], "reverse"),
        ]
        if anchors:
            entries.append(("dashed", _draw.COLORS["anchor"], "anchor Ai"))
        _draw.add_legend(fig, _draw.legend_handles(entries))
    if path is not None:
        _draw.save_figure(fig, path)
    return fig


def trajectory_png_bytes(
    scene: Scene,
    trajectory: Trajectory,
    *,
    anchors: Sequence[Pose] | None = None,
    size_px: int = 768,
) -> bytes:
    """PNG bytes of :func:`render_trajectory` (for a data URI sent to the feedback model)."""
    return _draw.figure_bytes(render_trajectory(scene, trajectory, anchors=anchors, size_px=size_px), "png")
