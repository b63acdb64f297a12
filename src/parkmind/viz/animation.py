"""Animated GIF of a closed-loop run: the car drives the executed motion over the scene, with the
reference path (dashed) and the executed path so far (solid, by driving direction).

Frames: at most ``max_frames`` knots of the executed run, evenly spaced in time (first and last
knot always included), played at ``fps`` frames per second; the last frame is held for
``HOLD_S``. At the defaults (150 frames, 640 px) a 50-120 s run of the built-in suite is a 15 s
clip of 0.3-0.6 MB, written in about 2 s on a 2-core sandbox.

How: the static picture (scene, reference, legend, title) is rendered once on the Agg canvas and
kept as a background; each frame restores it and draws only the moving artists (matplotlib
blitting: ``copy_from_bbox`` / ``restore_region`` / ``draw_artist``); the executed path is
added to that background piece by piece, so a frame costs the same early and late in the run.
The frames are quantised to ONE shared 255-colour palette (from preview frames with the whole
path and the car in each of its colours), so Pillow's GIF writer can store each frame as the
small rectangle that changed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib import rcParams
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgb
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon as PolygonPatch
from PIL import Image

from parkmind.geometry.footprint import footprint_corners
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.viz import _draw
from parkmind.viz.limits import check_frames
from parkmind.viz.scene_plot import draw_scene
from parkmind.viz.simulation_plot import (
    COLLISION_COLOR,
    DIRECTION_COLORS,
    add_simulation_legend,
    collision_point,
    direction_segments,
    draw_reference,
    legend_columns,
    simulation_legend,
    simulation_title,
)
from parkmind.viz.trajectory_plot import motion_direction

HOLD_S = 1.5  # [s] the last frame is shown this long before the GIF loops
PALETTE_COLORS = 255  # GIF palette size (one entry left for Pillow)
TITLE_LINE_PX = 18  # [px] extra figure height for the clock line of the title
LEGEND_ROW_PX = 22  # [px] extra figure height per additional legend row


def frame_indices(n_knots: int, max_frames: int) -> np.ndarray:
    """Knot indices of the frames: ``min(max_frames, n_knots)`` evenly spaced indices from 0 to
    ``n_knots - 1`` (both included, no duplicates)."""
    if n_knots < 1:
        raise ValueError("the run has no knots to animate")
    if max_frames < 2:
        raise ValueError(f"max_frames must be >= 2, got {max_frames}")
    n = min(max_frames, n_knots)
    return np.unique(np.round(np.linspace(0, n_knots - 1, n)).astype(int))


def _rgb(canvas) -> Image.Image:
    return Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy())


def animate_simulation(
    scene: Scene,
    reference: Trajectory,
    sim,
    path: str | Path,
    *,
    fps: float = 10.0,
    max_frames: int = 150,
    size_px: int = 640,
    title: str | None = None,
) -> Path:
    """Write a GIF of the closed-loop run ``sim`` (a :class:`~parkmind.control.SimulationResult`)
    tracking ``reference`` on ``scene`` (both local frame) to ``path`` (suffix ``.gif``) and
    return the path. ``fps`` frames per second of playback, ``max_frames`` frames at most (the
    run is subsampled evenly in time), ``size_px`` the longer side of the picture. The first
    collision, if any, appears as a red footprint and an X at the contact point from its time on.
    """
    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise ValueError(f"{path}: animations are written as GIF; use the suffix .gif")
    if not (fps > 0 and math.isfinite(fps)):
        raise ValueError(f"fps must be a positive number, got {fps}")
    executed = sim.trajectory
    idx = frame_indices(len(executed), max_frames)
    duration = float(executed.t[-1] - executed.t[0]) if len(executed) > 1 else 0.0
    speedup = duration / max(len(idx) / fps, 1e-9)

    width, height = _draw.figure_size_px(scene, size_px)
    n_legend = len(simulation_legend(sim, obstacles=False))
    legend_rows = -(-n_legend // legend_columns(width, n_legend))
    full_height = height + TITLE_LINE_PX + (legend_rows - 1) * LEGEND_ROW_PX
    check_frames(min(max_frames, len(idx)), width, full_height)  # the frames are held in memory until written
    fig = _draw.new_figure(width, full_height)
    ax = fig.add_subplot()
    # The static title gets a blank last line; the clock is drawn there, alone, every frame.
    draw_scene(ax, scene, title=simulation_title(scene, sim, title) + "\n ")
    draw_reference(ax, reference)
    add_simulation_legend(fig, sim, obstacles=False)
    pad = float(rcParams["axes.titlepad"])
    clock = ax.annotate("", xy=(0.5, 1.0), xycoords="axes fraction", xytext=(0.0, pad), textcoords="offset points",
                        ha="center", va="baseline", fontsize=_draw.FONT_PT + 1, animated=True, annotation_clip=False)

    car = _Car(ax, scene, executed)
    segs, colors = direction_segments(executed)
    piece = LineCollection([], linewidths=2.5, zorder=6, capstyle="round", animated=True)
    ax.add_collection(piece, autolim=False)
    hit_x, hit_y = (np.nan, np.nan) if sim.collision is None else collision_point(scene, sim.collision)
    hit = Line2D([hit_x], [hit_y], marker="X", markersize=13, color=COLLISION_COLOR, markeredgecolor="white",
                 markeredgewidth=1.2, linestyle="none", zorder=9, animated=True)
    ax.add_line(hit)
    t_hit = math.inf if sim.collision is None else sim.collision.time

    canvas = fig.canvas
    canvas.draw()  # lays the figure out once; animated artists are skipped
    fig.set_layout_engine("none")  # keep that layout for every frame
    background = canvas.copy_from_bbox(fig.bbox)

    def draw_path(k0: int, k1: int) -> None:  # executed path from knot k0 to knot k1
        if k1 > k0:
            piece.set_segments(segs[k0:k1])
            piece.set_colors(colors[k0:k1])
            ax.draw_artist(piece)

    # One palette for every frame, from previews with the whole path and both car colours.
    previews = []
    for k in car.preview_knots():
        canvas.restore_region(background)
        draw_path(0, len(segs))
        car.draw(k, hit=executed.t[k] >= t_hit - 1e-9)
        ax.draw_artist(hit)
        previews.append(_rgb(canvas))
    palette = _shared_palette(previews)

    frames: list[Image.Image] = []
    done = 0  # the path up to this knot is part of the background
    for k in idx:
        canvas.restore_region(background)
        draw_path(done, k)
        background, done = canvas.copy_from_bbox(fig.bbox), k
        hit_now = executed.t[k] >= t_hit - 1e-9
        car.draw(k, hit=hit_now)
        if hit_now:
            ax.draw_artist(hit)
        clock.set_text(_clock(float(executed.t[k]), float(executed.v[k]), speedup))
        ax.draw_artist(clock)
        frames.append(_rgb(canvas).quantize(palette=palette, dither=Image.Dither.NONE))
    step_ms = 1000.0 / fps
    durations = [int(round(step_ms))] * (len(frames) - 1) + [int(round(max(step_ms, 1000.0 * HOLD_S)))]
    frames[0].save(path, format="GIF", save_all=True, append_images=frames[1:], duration=durations, loop=0)
    return path


def _clock(t: float, v: float, speedup: float) -> str:
    return f"t = {t:.1f} s, v = {v:+.2f} m/s (playback x{speedup:.1f})"


def _shared_palette(images: list[Image.Image]) -> Image.Image:
    """A ``PALETTE_COLORS``-colour palette image covering every colour of ``images``."""
    montage = Image.new("RGB", (images[0].width, images[0].height * len(images)))
    for i, im in enumerate(images):
        montage.paste(im, (0, i * im.height))
    return montage.quantize(colors=PALETTE_COLORS, method=Image.Quantize.MEDIANCUT)


class _Car:
    """The moving car: footprint (filled, coloured by direction; red from the collision on), a
    heading line from the footprint centre to the front bumper, a dot at the reference point."""

    def __init__(self, ax, scene: Scene, executed: Trajectory):
        self.ax, self.veh, self.traj = ax, scene.vehicle, executed
        self.corners = footprint_corners(scene.vehicle, executed.poses)  # (K, 4, 2)
        d = motion_direction(executed)
        self.direction = np.concatenate([d, d[-1:]]) if len(d) else np.zeros(1, dtype=int)
        self.body = PolygonPatch(self.corners[0], closed=True, linewidth=1.8, zorder=6.4, animated=True)
        self.nose = Line2D([], [], linewidth=2.0, zorder=6.5, animated=True)
        self.dot = Line2D([], [], marker="o", markersize=4, linestyle="none", zorder=6.5, animated=True)
        ax.add_patch(self.body)
        ax.add_line(self.nose)
        ax.add_line(self.dot)

    def color(self, k: int, hit: bool) -> str:
        if hit:
            return COLLISION_COLOR
        return DIRECTION_COLORS[int(self.direction[k])] if self.direction[k] else DIRECTION_COLORS[1]

    def preview_knots(self) -> list[int]:
        """The last knot plus the first knot of each driving direction (for the palette)."""
        knots = {len(self.traj) - 1}
        for sign in (1, -1):
            hits = np.flatnonzero(self.direction == sign)
            if len(hits):
                knots.add(int(hits[0]))
        return sorted(knots)

    def draw(self, k: int, *, hit: bool) -> None:
        color = self.color(k, hit)
        x, y, th = float(self.traj.x[k]), float(self.traj.y[k]), float(self.traj.theta[k])
        c, s = math.cos(th), math.sin(th)
        front = self.veh.length - self.veh.rear_overhang
        self.body.set_xy(self.corners[k])
        self.body.set_facecolor((*to_rgb(color), 0.35))
        self.body.set_edgecolor(color)
        self.nose.set_data([x + self.veh.center_offset * c, x + front * c], [y + self.veh.center_offset * s, y + front * s])
        self.nose.set_color(color)
        self.dot.set_data([x], [y])
        self.dot.set_color(color)
        for artist in (self.body, self.nose, self.dot):
            self.ax.draw_artist(artist)
