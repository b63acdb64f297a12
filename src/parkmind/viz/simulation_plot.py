"""Closed-loop pictures: the reference (dashed) against the executed motion (solid, coloured by
driving direction), sampled executed footprints, the final footprint and the first collision.

The reference is what the planner produced (``parkmind.trajectory.Trajectory``), the executed
motion what :func:`parkmind.control.simulate` drove (``SimulationResult``); both are in the
scene's local frame. The collision marker is an X at the *contact point*: the centroid of the
overlap between the footprint at the first violating knot and the obstacle (for a boundary
violation, the part of the footprint outside the workspace); the footprint there is drawn red.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from parkmind.geometry.footprint import footprint, footprint_corners
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.viz import _draw
from parkmind.viz.scene_plot import SCENE_LEGEND, draw_scene
from parkmind.viz.trajectory_plot import footprint_indices, motion_direction

COLLISION_COLOR = "#d62728"  # red, distinct from the goal's paperRed at full saturation
REFERENCE_COLOR = "#5f6368"  # dark grey dashed line: what the planner asked for
DIRECTION_COLORS = {1: _draw.COLORS["forward"], -1: _draw.COLORS["reverse"], 0: _draw.COLORS["grid_major"]}


def direction_segments(trajectory: Trajectory) -> tuple[np.ndarray, list[str]]:
    """Line pieces ``(K-1, 2, 2)`` of the reference-point path and their colours by direction."""
    d = motion_direction(trajectory)
    pts = np.column_stack([trajectory.x, trajectory.y])
    segs = np.stack([pts[:-1], pts[1:]], axis=1) if len(pts) > 1 else np.zeros((0, 2, 2))
    return segs, [DIRECTION_COLORS[int(s)] for s in d]


def collision_point(scene: Scene, collision) -> tuple[float, float]:
    """Contact point of a :class:`~parkmind.control.Collision` (local frame): the centroid of the
    footprint's overlap with the obstacle (or of its part outside the workspace); for a mere
    touch, the footprint point nearest to the obstacle (or the workspace boundary)."""
    fp = footprint(scene.vehicle, collision.pose)
    if collision.kind == "obstacle" and collision.obstacle is not None:
        other = scene.obstacles[collision.obstacle]
        overlap = fp.intersection(other)
    else:
        other = scene.workspace.exterior
        overlap = fp.difference(scene.workspace)
    if not overlap.is_empty and overlap.area > 0.0:
        c = overlap.centroid
        return float(c.x), float(c.y)
    from shapely.ops import nearest_points

    p = nearest_points(fp.exterior, other)[0]
    return float(p.x), float(p.y)


def draw_reference(ax, reference: Trajectory) -> None:
    """The reference path as a dashed grey line (under the executed path)."""
    ax.plot(reference.x, reference.y, color=REFERENCE_COLOR, linestyle=(0, (4, 3)), linewidth=1.6, zorder=5.8)


def draw_collision(ax, scene: Scene, collision) -> tuple[float, float]:
    """Red footprint at the first violating knot and an X at the contact point; returns the point."""
    corners = footprint_corners(scene.vehicle, collision.pose)
    ring = np.vstack([corners, corners[:1]])
    ax.fill(corners[:, 0], corners[:, 1], facecolor=COLLISION_COLOR, alpha=0.25, edgecolor="none", zorder=6.5)
    ax.plot(ring[:, 0], ring[:, 1], color=COLLISION_COLOR, linewidth=1.8, zorder=6.5)
    px, py = collision_point(scene, collision)
    ax.plot([px], [py], marker="X", markersize=13, color=COLLISION_COLOR, markeredgecolor="white",
            markeredgewidth=1.2, linestyle="none", zorder=9)
    return px, py


def simulation_title(scene: Scene, sim, title: str | None) -> str:
    """Default title: scene, closed-loop status, final and tracking errors."""
    if title is not None:
        return _draw.scene_title(scene, title)
    head = f"{scene.name}: closed loop {sim.status}"
    if sim.collision is not None:
        head += f" at t = {sim.collision.time:.2f} s"
    errors = (f"final {sim.final_position_error:.3f} m / {sim.final_heading_error_deg:.2f}°, "
              f"lateral max {100 * sim.max_lateral_error:.1f} cm")
    return _draw.scene_title(scene, f"{head}\n{errors}")


LEGEND_ENTRY_PX = 125  # [px] room per legend entry: a narrow figure gets a second legend row


def legend_columns(width_px: float, n_entries: int) -> int:
    """Legend entries per row that fit a figure ``width_px`` wide."""
    return max(1, min(n_entries, int(width_px // LEGEND_ENTRY_PX)))


def add_simulation_legend(fig: Figure, sim, *, obstacles: bool = True) -> None:
    """The legend row(s) under the axes, as many entries per row as fit the figure width."""
    handles = simulation_legend(sim, obstacles=obstacles)
    ncol = legend_columns(fig.get_figwidth() * _draw.DPI, len(handles))
    fig.legend(handles=handles, loc="outside lower center", ncol=ncol, fontsize=_draw.FONT_PT - 1,
               frameon=False, handlelength=1.6, columnspacing=1.2)


def simulation_legend(sim, *, obstacles: bool = True) -> list:
    entries = SCENE_LEGEND[2 if obstacles else 3:] + [
        ("dashed", REFERENCE_COLOR, "reference"),
        ("line", _draw.COLORS["forward"], "executed fwd"),
        ("line", _draw.COLORS["reverse"], "executed rev"),
    ]
    handles = _draw.legend_handles(entries)
    if sim.collision is not None:
        handles.append(Line2D([], [], color=COLLISION_COLOR, marker="X", markersize=10, markeredgecolor="white",
                              linestyle="none", label="collision"))
    return handles


def render_simulation(
    scene: Scene,
    reference: Trajectory,
    sim,
    path: str | Path | None = None,
    *,
    footprint_every: int | None = None,
    size_px: int = 768,
    show_grid: bool = True,
    title: str | None = None,
    ax=None,
) -> Figure:
    """Picture of a closed-loop run: ``reference`` dashed, the executed path ``sim`` (a
    :class:`~parkmind.control.SimulationResult`) solid and coloured by direction, executed
    footprints sampled as in :func:`parkmind.viz.render_trajectory` (``footprint_every``), the
    final executed footprint filled, and the first collision (red footprint, X at the contact
    point). ``path``, ``size_px``, ``ax`` as in :func:`parkmind.viz.render_scene`."""
    own = ax is None
    if own:
        fig = _draw.new_figure(*_draw.figure_size_px(scene, size_px))
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    draw_scene(ax, scene, show_grid=show_grid, title=simulation_title(scene, sim, title))
    executed = sim.trajectory
    draw_reference(ax, reference)
    segs, colors = direction_segments(executed)
    if len(segs):
        ax.add_collection(LineCollection(segs, colors=colors, linewidths=2.5, zorder=6, capstyle="round"))
    idx = footprint_indices(executed, footprint_every)
    if len(idx):
        d = motion_direction(executed)
        knot_dir = np.concatenate([d, d[-1:]]) if len(d) else np.zeros(1, dtype=int)
        ax.add_collection(PolyCollection(
            footprint_corners(scene.vehicle, executed.poses[idx]), facecolors="none",
            edgecolors=[DIRECTION_COLORS[int(knot_dir[i])] for i in idx], linewidths=0.9, alpha=0.7, zorder=4.5,
        ))
        last = Pose(float(executed.x[-1]), float(executed.y[-1]), float(executed.theta[-1]))
        color = DIRECTION_COLORS[int(knot_dir[-1])] if knot_dir[-1] else _draw.COLORS["forward"]
        _draw.draw_pose(ax, scene, last, color=color, fill_alpha=0.3, linewidth=1.6, arrow=False, zorder=6.2)
    if sim.collision is not None:
        draw_collision(ax, scene, sim.collision)
    if own:
        add_simulation_legend(fig, sim)
    if path is not None:
        _draw.save_figure(fig, path)
    return fig
