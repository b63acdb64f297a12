"""Every planner's trajectory for one scene, side by side (the paper's qualitative figure).

One panel per planner, left to right in the order given: the scene (workspace, obstacles,
start and goal footprints), the planned trajectory coloured by driving direction (forward blue,
reverse purple) with sampled footprints, and the plan's anchors as orange markers. The panel
frame is green with a check mark for a success and red with a cross for a failure (the caller
decides what success means; the benchmark report uses closed-loop success when the runs were
executed, planning success otherwise); a panel without a trajectory says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from matplotlib.figure import Figure
from shapely.plotting import patch_from_polygon

from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.viz import _draw
from parkmind.viz.trajectory_plot import draw_trajectory

OK_COLOR = "#2f7a4c"  # paperGreen
FAIL_COLOR = "#a84141"  # paperRed
NEUTRAL_COLOR = "#6b7075"
FRAME_WIDTH = 3.0  # [pt]
MAX_FIGURE_PX = 2400  # widest figure [px]; panels shrink to fit


@dataclass(frozen=True)
class Panel:
    """One planner's panel: ``label`` (title), its ``trajectory`` (local frame, or None),
    ``anchors`` (local-frame poses), ``success`` (True / False / None: grey frame, no mark) and
    ``note`` (a short second title line, e.g. the status)."""

    label: str
    trajectory: Trajectory | None = None
    anchors: Sequence[Pose] = ()
    success: bool | None = None
    note: str = ""


def _draw_panel(ax, scene: Scene, panel: Panel) -> None:
    major = _draw.setup_axes(ax, scene, show_grid=False)
    _draw.draw_workspace(ax, scene)
    for obstacle in scene.obstacles:
        ax.add_patch(patch_from_polygon(obstacle, facecolor=_draw.COLORS["obstacle"],
                                        edgecolor=_draw.COLORS["obstacle_edge"], linewidth=0.8, zorder=2))
    _draw.draw_pose(ax, scene, scene.start, color=_draw.COLORS["start"], linewidth=1.5)
    _draw.draw_pose(ax, scene, scene.goal, color=_draw.COLORS["goal"], linestyle="--", fill_alpha=0.15, linewidth=1.5)
    if panel.trajectory is not None and len(panel.trajectory) > 0:
        draw_trajectory(ax, scene, panel.trajectory)
    else:
        ax.text(0.5, 0.5, "no trajectory", transform=ax.transAxes, ha="center", va="center",
                fontsize=_draw.FONT_PT, color=NEUTRAL_COLOR, zorder=9,
                bbox={"boxstyle": "round,pad=0.3", "facecolor": "white", "edgecolor": NEUTRAL_COLOR})
    if panel.anchors:
        ax.plot([a.x for a in panel.anchors], [a.y for a in panel.anchors], linestyle="none", marker="o",
                markersize=5, markerfacecolor=_draw.COLORS["anchor"], markeredgecolor="white", zorder=7)
    _draw.add_scale_bar(ax, scene, major)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_xlabel("")
    ax.set_ylabel("")
    color = NEUTRAL_COLOR if panel.success is None else (OK_COLOR if panel.success else FAIL_COLOR)
    mark = "" if panel.success is None else (" \u2713" if panel.success else " \u2717")
    for spine in ax.spines.values():
        spine.set_edgecolor(color)
        spine.set_linewidth(FRAME_WIDTH)
    title = panel.label + mark + (f"\n{panel.note}" if panel.note else "")
    ax.set_title(title, fontsize=_draw.FONT_PT, color=color)


def render_comparison(
    scene: Scene,
    panels: Sequence[Panel],
    *,
    path: str | Path | None = None,
    panel_px: int = 420,
    title: str | None = None,
) -> Figure:
    """One figure with a panel per entry of ``panels`` (see :class:`Panel`); returns it and
    writes ``path`` (.png/.svg/.pdf) if given. ``panel_px`` is the longer side of one panel's
    figure area [px] (panels shrink so the figure stays within ``MAX_FIGURE_PX``)."""
    if not panels:
        raise ValueError("render_comparison needs at least one panel")
    n = len(panels)
    panel_px = max(200, min(int(panel_px), MAX_FIGURE_PX // n))
    x0, y0, x1, y1 = _draw.view_box(scene)
    aspect = (y1 - y0) / (x1 - x0)
    w = panel_px if aspect <= 1.0 else panel_px / aspect
    h = w * aspect
    fig = _draw.new_figure(int(n * w + 20), int(h + 110))
    axes = fig.subplots(1, n, squeeze=False)[0]
    for ax, panel in zip(axes, panels):
        _draw_panel(ax, scene, panel)
    fig.suptitle(_draw.scene_title(scene, title), fontsize=_draw.FONT_PT + 1)
    entries = [("line", _draw.COLORS["start"], "start"), ("dashed", _draw.COLORS["goal"], "goal"),
               ("line", _draw.COLORS["forward"], "forward"), ("line", _draw.COLORS["reverse"], "reverse")]
    if any(p.anchors for p in panels):
        entries.append(("marker", _draw.COLORS["anchor"], "anchor"))
    _draw.add_legend(fig, _draw.legend_handles(entries))
    if path is not None:
        _draw.save_figure(fig, path)
    return fig


def comparison_png_bytes(scene: Scene, panels: Sequence[Panel], **kw) -> bytes:
    """PNG bytes of :func:`render_comparison` (for a data URI in the benchmark report)."""
    return _draw.figure_bytes(render_comparison(scene, panels, **kw), "png")
