"""Scene pictures: workspace, numbered obstacles, start and goal footprints, metric grid.

The picture is drawn in the scene's *local* frame (the frame of every computation); when the
scene was shifted (``scene.origin != (0, 0)``) the title says so, so coordinates read off the
picture plus the origin give world coordinates. Obstacles carry their index in
``scene.obstacles``: the language model refers to obstacles by that number.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from parkmind.scene.scene import Scene
from parkmind.viz import _draw

SCENE_LEGEND = [
    ("patch", _draw.COLORS["free"], "free space"),
    ("hatch", _draw.COLORS["outside"], "outside workspace"),
    ("patch", _draw.COLORS["obstacle"], "obstacle (index)"),
    ("line", _draw.COLORS["start"], "start"),
    ("dashed", _draw.COLORS["goal"], "goal"),
]


def draw_scene(ax, scene: Scene, *, show_grid: bool = True, title: str | None = None) -> float:
    """Draw ``scene`` into the matplotlib axes ``ax``; returns the major grid step [m]."""
    major = _draw.setup_axes(ax, scene, show_grid=show_grid)
    _draw.draw_workspace(ax, scene)
    _draw.draw_obstacles(ax, scene)
    _draw.draw_pose(ax, scene, scene.start, color=_draw.COLORS["start"], label="start")
    _draw.draw_pose(ax, scene, scene.goal, color=_draw.COLORS["goal"], label="goal", linestyle="--", fill_alpha=0.15)
    _draw.add_scale_bar(ax, scene, major)
    ax.set_title(_draw.scene_title(scene, title), fontsize=_draw.FONT_PT + 1)
    return major


def render_scene(
    scene: Scene,
    path: str | Path | None = None,
    *,
    size_px: int = 768,
    show_grid: bool = True,
    title: str | None = None,
    ax=None,
) -> Figure:
    """Picture of ``scene``; returns the matplotlib :class:`~matplotlib.figure.Figure`.

    The longer side of the figure is ``size_px`` pixels (the other follows the workspace aspect
    ratio). With ``path`` the figure is also written there, format by suffix (``.png``, ``.svg``,
    ``.pdf``); a missing parent directory raises :class:`OSError`. With ``ax`` the scene is drawn
    into that existing axes (``size_px`` is then ignored, no legend is added) and its figure is
    returned. The grid has major steps of {1, 2, 5} x 10^k m (5 m major / 1 m minor for 20-40 m
    scenes); the scale bar is one major step long.
    """
    if ax is None:
        fig = _draw.new_figure(*_draw.figure_size_px(scene, size_px))
        ax = fig.add_subplot()
        draw_scene(ax, scene, show_grid=show_grid, title=title)
        _draw.add_legend(fig, _draw.legend_handles(SCENE_LEGEND))
    else:
        fig = ax.figure
        draw_scene(ax, scene, show_grid=show_grid, title=title)
    if path is not None:
        _draw.save_figure(fig, path)
    return fig


def scene_png_bytes(scene: Scene, size_px: int = 768) -> bytes:
    """PNG bytes of :func:`render_scene` (for a ``data:image/png;base64,...`` URI)."""
    return _draw.figure_bytes(render_scene(scene, size_px=size_px), "png")
