"""Drawing primitives shared by the scene and trajectory plots (matplotlib, Agg only).

Nothing here touches pyplot: figures are :class:`matplotlib.figure.Figure` objects rendered by
the Agg (PNG) or SVG canvases, so no display and no global figure registry are involved.
Sizes: ``DPI`` pixels per inch, so a figure of ``size_px`` pixels is ``size_px / DPI`` inches
and font sizes in points are ``DPI / 72`` pixels each.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import shapely
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar
from shapely.geometry import Polygon, box
from shapely.ops import polylabel
from shapely.plotting import patch_from_polygon

from parkmind.geometry.footprint import footprint_corners
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.viz.limits import check_figure_px, check_size_px

DPI = 100  # [px/inch]
FONT_PT = 11.0  # [pt] base font size; 15 px at DPI = 100
MARGIN_M = 0.5  # [m] view margin around the workspace bounds
SAVE_FORMATS = ("png", "svg", "pdf")
MAX_MAJOR_INTERVALS = 9  # major grid lines per view extent, at most

# Colours: the paper's palette (paperBlue, paperGreen, ...) plus purple for reverse motion.
COLORS = {
    "free": "#fbfaf5",
    "outside": "#d5d8db",
    "outside_hatch": "#9aa0a6",
    "boundary": "#1f2328",
    "obstacle": "#8a9096",
    "obstacle_edge": "#2b2f33",
    "start": "#2f7a4c",  # paperGreen
    "goal": "#a84141",  # paperRed
    "anchor": "#c27422",  # paperOrange
    "forward": "#2c5c82",  # paperBlue
    "reverse": "#7b3fa0",  # purple, as in the paper's Fig. 6
    "grid_major": "#9aa0a6",
    "grid_minor": "#dfe1e3",
}

# -- figure and axes -----------------------------------------------------------------------------
_DECOR_W = 80  # [px] y tick labels + y label
_DECOR_H = 150  # [px] title (two lines) + x tick labels + x label + legend row


def view_box(scene: Scene) -> tuple[float, float, float, float]:
    """Axis limits ``(xmin, ymin, xmax, ymax)`` in the local frame: workspace bounds + margin. [m]"""
    x0, y0, x1, y1 = scene.workspace.bounds
    return (x0 - MARGIN_M, y0 - MARGIN_M, x1 + MARGIN_M, y1 + MARGIN_M)


def figure_size_px(scene: Scene, size_px: int) -> tuple[int, int]:
    """Figure ``(width, height)`` in pixels: the longer side is ``size_px``, the shorter one
    follows the workspace aspect ratio (plus room for labels), at least ``0.45 * size_px``."""
    check_size_px(size_px)
    x0, y0, x1, y1 = view_box(scene)
    aspect = (y1 - y0) / (x1 - x0)
    w, h = size_px, (size_px - _DECOR_W) * aspect + _DECOR_H
    if h > size_px:  # height-limited: fit the height, shrink the width
        w, h = (size_px - _DECOR_H) / aspect + _DECOR_W, size_px
    lo = 0.45 * size_px
    w, h = (min(max(v, lo), size_px) for v in (w, h))
    return int(round(w)), int(round(h))


def new_figure(width_px: int, height_px: int) -> Figure:
    check_figure_px(width_px, height_px)  # every figure of parkmind.viz starts here
    fig = Figure(figsize=(width_px / DPI, height_px / DPI), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)  # explicit Agg canvas: no display, no pyplot state
    fig.get_layout_engine().set(w_pad=4 / DPI, h_pad=4 / DPI)
    return fig


def nice_steps(extent: float) -> tuple[float, float]:
    """Major and minor grid steps for an extent [m]: major in {1, 2, 5} x 10^k with at most 9
    major intervals (about 75 px apart at 768 px); minor = major/5 (major/2 for the 2 x 10^k
    steps). 10-45 m -> (5, 1) except (2, 1) for 9-18 m."""
    extent = max(float(extent), 1e-6)
    k = math.floor(math.log10(extent / MAX_MAJOR_INTERVALS))
    for exp in (k, k + 1):
        for m in (1.0, 2.0, 5.0):
            major = m * 10.0**exp
            if extent / major <= MAX_MAJOR_INTERVALS + 1e-9:
                return major, major / (2.0 if m == 2.0 else 5.0)
    return 10.0 ** (k + 2), 10.0 ** (k + 2) / 5.0  # unreachable for finite extents


def setup_axes(ax, scene: Scene, *, show_grid: bool) -> float:
    """Equal-aspect axes on the view box with a metric grid; returns the major step [m]."""
    from matplotlib.ticker import MultipleLocator

    x0, y0, x1, y1 = view_box(scene)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_facecolor(COLORS["free"])
    major, minor = nice_steps(max(x1 - x0, y1 - y0))
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(MultipleLocator(major))
        axis.set_minor_locator(MultipleLocator(minor))
    ax.tick_params(labelsize=FONT_PT - 1)
    local = scene.origin != (0.0, 0.0)
    ax.set_xlabel("x local [m]" if local else "x [m]", fontsize=FONT_PT)
    ax.set_ylabel("y local [m]" if local else "y [m]", fontsize=FONT_PT)
    if show_grid:
        ax.set_axisbelow(True)
        ax.grid(True, which="major", color=COLORS["grid_major"], linewidth=0.8)
        ax.grid(True, which="minor", color=COLORS["grid_minor"], linewidth=0.6)
    return major


def scene_title(scene: Scene, title: str | None) -> str:
    """``title`` (default ``"<name> (<family>)"``) plus the local-frame note if the origin is shifted."""
    text = title if title is not None else f"{scene.name} ({scene.family})"
    if scene.origin != (0.0, 0.0):
        text += f"\nlocal frame, origin ({scene.origin[0]:.10g}, {scene.origin[1]:.10g}) m"
    return text


_CORNERS = ("lower right", "lower left", "upper right", "upper left")


def scale_bar_corner(scene: Scene, length_m: float) -> str:
    """The axes corner where the scale bar hides the least: outside-workspace area is free to
    cover, free space costs 1, obstacles and the start/goal footprints cost 20 per m^2."""
    from parkmind.geometry.footprint import footprint

    x0, y0, x1, y1 = view_box(scene)
    ext = max(x1 - x0, y1 - y0)
    w, h = 1.15 * length_m + 0.04 * ext, 0.075 * ext  # [m] about the bar's box at 768 px
    boxes = {
        "lower right": box(x1 - w, y0, x1, y0 + h),
        "lower left": box(x0, y0, x0 + w, y0 + h),
        "upper right": box(x1 - w, y1 - h, x1, y1),
        "upper left": box(x0, y1 - h, x0 + w, y1),
    }
    important = shapely.union_all(
        [*scene.obstacles, footprint(scene.vehicle, scene.start), footprint(scene.vehicle, scene.goal)]
    )
    def cost(region):
        return 20.0 * region.intersection(important).area + region.intersection(scene.workspace).area

    return min(_CORNERS, key=lambda c: (round(cost(boxes[c]), 6), _CORNERS.index(c)))


def add_scale_bar(ax, scene: Scene, length_m: float) -> None:
    bar = AnchoredSizeBar(
        ax.transData,
        length_m,
        f"{length_m:g} m",
        loc=scale_bar_corner(scene, length_m),
        pad=0.3,
        borderpad=0.4,
        sep=3,
        color=COLORS["boundary"],
        frameon=True,
        size_vertical=length_m / 25.0,
        fontproperties={"size": FONT_PT - 1, "weight": "bold"},
    )
    bar.patch.set_alpha(0.85)
    bar.set_zorder(6)
    ax.add_artist(bar)


# -- scene content ---------------------------------------------------------------------------------
def draw_workspace(ax, scene: Scene) -> None:
    """Outside of W hatched grey, W itself the light axes background, boundary in black."""
    outside = box(*view_box(scene)).difference(scene.workspace)
    if not outside.is_empty:
        ax.add_patch(
            patch_from_polygon(
                outside,
                facecolor=COLORS["outside"],
                edgecolor=COLORS["outside_hatch"],
                hatch="//",
                linewidth=0.0,
                zorder=1,
            )
        )
    ax.add_patch(
        patch_from_polygon(scene.workspace, facecolor="none", edgecolor=COLORS["boundary"], linewidth=2.0, zorder=3)
    )


def label_point(poly: Polygon) -> tuple[float, float]:
    """A point well inside ``poly`` for its label: the centroid if it is inside, else the pole of
    inaccessibility."""
    if poly.geom_type == "MultiPolygon":
        poly = max(poly.geoms, key=lambda g: g.area)
    c = poly.centroid
    if poly.contains(c):
        return c.x, c.y
    p = polylabel(poly, tolerance=max(1e-3, 0.01 * math.sqrt(poly.area)))
    return p.x, p.y


def draw_obstacles(ax, scene: Scene) -> None:
    """Filled obstacles, each labelled with its index in ``scene.obstacles``. The label sits
    inside the obstacle, or beside it with a leader line when the label would hide most of it."""
    view = box(*view_box(scene))
    unit = label_unit(scene)
    placed = ax.__dict__.setdefault("_parkmind_label_spots", [])
    for i, obstacle in enumerate(scene.obstacles):
        ax.add_patch(
            patch_from_polygon(
                obstacle,
                facecolor=COLORS["obstacle"],
                edgecolor=COLORS["obstacle_edge"],
                linewidth=1.2,
                zorder=2,
            )
        )
        visible = obstacle.intersection(view)
        if visible.is_empty or visible.area <= 0.0:
            continue
        x, y = label_point(visible)
        style = {
            "ha": "center",
            "va": "center",
            "fontsize": FONT_PT,
            "fontweight": "bold",
            "color": "black",
            "zorder": 7,
            "bbox": {"boxstyle": "round,pad=0.2", "facecolor": "white", "edgecolor": COLORS["obstacle_edge"], "alpha": 0.9},
        }
        if visible.area >= 1.5 * unit**2:
            ax.text(x, y, str(i), **style)
            placed.append(np.array([x, y]))
            continue
        spot = _beside(scene, np.array([x, y]), unit, placed)
        placed.append(spot)
        ax.annotate(
            str(i),
            xy=(x, y),
            xytext=tuple(spot),
            arrowprops={"arrowstyle": "-", "color": COLORS["obstacle_edge"], "linewidth": 1.0, "shrinkA": 0, "shrinkB": 0},
            **style,
        )


def label_unit(scene: Scene) -> float:
    """About the size of a short label (30 px at 768 px) in metres."""
    x0, y0, x1, y1 = view_box(scene)
    return 0.04 * max(x1 - x0, y1 - y0)


def _beside(scene: Scene, point: np.ndarray, unit: float, placed: list) -> np.ndarray:
    """A label spot about 1.5 label sizes from ``point``: up, down, left, right, then the
    diagonals; the first whose label box is in free space and not crowding a placed label."""
    x0, y0, x1, y1 = view_box(scene)
    dirs = [(0, 1), (0, -1), (-1, 0), (1, 0), (-1, 1), (1, 1), (-1, -1), (1, -1)]
    best = None
    for order, (dx, dy) in enumerate(dirs):
        d = np.array([dx, dy], dtype=float) / math.hypot(dx, dy)
        spot = point + 1.5 * unit * d
        inside = x0 + unit / 2 < spot[0] < x1 - unit / 2 and y0 + unit / 2 < spot[1] < y1 - unit / 2
        area = box(spot[0] - unit / 2, spot[1] - unit / 3, spot[0] + unit / 2, spot[1] + unit / 3)
        free = inside and scene.free_space.contains(area)
        crowded = any(abs(spot[0] - q[0]) < 1.2 * unit and abs(spot[1] - q[1]) < 0.8 * unit for q in placed)
        score = (not free, crowded, order)
        if best is None or score < best[0]:
            best = (score, spot)
    return best[1]


def draw_pose(
    ax,
    scene: Scene,
    pose: Pose,
    *,
    color: str,
    label: str | None = None,
    linestyle: str = "-",
    fill_alpha: float = 0.25,
    linewidth: float = 2.0,
    arrow: bool = True,
    zorder: float = 5,
) -> None:
    """Footprint of ``pose`` (local frame), a heading arrow from the footprint centre to beyond
    the front bumper, a dot at the reference point and an optional text label beside the car."""
    veh = scene.vehicle
    corners = footprint_corners(veh, pose)
    ax.fill(corners[:, 0], corners[:, 1], facecolor=color, alpha=fill_alpha, edgecolor="none", zorder=zorder)
    ring = np.vstack([corners, corners[:1]])
    ax.plot(ring[:, 0], ring[:, 1], color=color, linewidth=linewidth, linestyle=linestyle, zorder=zorder)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    centre = np.array([pose.x + veh.center_offset * c, pose.y + veh.center_offset * s])
    if arrow:
        tip = centre + _ray_length(scene, centre, c, s, 0.75 * veh.length) * np.array([c, s])
        ax.annotate(
            "",
            xy=tuple(tip),
            xytext=tuple(centre),
            arrowprops={
                "arrowstyle": "-|>,head_width=0.35,head_length=0.7",
                "color": color,
                "linewidth": 2.0,
                "shrinkA": 0,
                "shrinkB": 0,
            },
            zorder=zorder + 0.5,
            annotation_clip=False,
        )
    ax.plot([pose.x], [pose.y], marker="o", markersize=4, color=color, zorder=zorder + 0.5)
    if label:
        x, y = _label_spot(ax, scene, pose, centre)
        ax.text(
            x,
            y,
            label,
            ha="center",
            va="center",
            fontsize=FONT_PT,
            fontweight="bold",
            color=color,
            zorder=8,
            bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "edgecolor": color, "alpha": 0.9},
        )


def _ray_length(scene: Scene, start: np.ndarray, c: float, s: float, length: float) -> float:
    """``length`` shortened so that the ray from ``start`` along ``(c, s)`` ends inside the view
    (the heading arrow of a car nosed into a wall stays in the picture). [m]"""
    x0, y0, x1, y1 = view_box(scene)
    pad = 0.25 * MARGIN_M
    for p, d, lo, hi in ((start[0], c, x0 + pad, x1 - pad), (start[1], s, y0 + pad, y1 - pad)):
        if d > 1e-12:
            length = min(length, (hi - p) / d)
        elif d < -1e-12:
            length = min(length, (lo - p) / d)
    return max(length, 0.0)


def _label_spot(ax, scene: Scene, pose: Pose, centre: np.ndarray) -> np.ndarray:
    """Centre of a pose label (data coordinates): beside the car (upper side first, then the
    lower side), else ahead of the heading arrow, else behind the car, at one or two label
    distances; the first spot in free space and not crowding a label already placed on ``ax``
    (free space matters more than crowding)."""
    veh = scene.vehicle
    h = np.array([np.cos(pose.theta), np.sin(pose.theta)])
    n = np.array([-h[1], h[0]])
    if n[1] < 0 or (n[1] == 0 and n[0] < 0):
        n = -n
    x0, y0, x1, y1 = view_box(scene)
    unit = label_unit(scene)
    bases = [
        (centre + veh.half_width * n, n, 0.75),
        (centre - veh.half_width * n, -n, 0.75),
        (centre + 0.75 * veh.length * h, h, 1.5),
        (centre - 0.5 * veh.length * h, -h, 1.5),
    ]
    placed = ax.__dict__.setdefault("_parkmind_label_spots", [])
    best = None
    for order, (reach, (edge, d, k)) in enumerate((r, b) for r in (1.0, 2.2) for b in bases):
        spot = edge + reach * k * unit * d
        inside = x0 + unit < spot[0] < x1 - unit and y0 + unit / 2 < spot[1] < y1 - unit / 2
        area = box(spot[0] - 0.8 * unit, spot[1] - 0.3 * unit, spot[0] + 0.8 * unit, spot[1] + 0.3 * unit)
        free = inside and scene.free_space.contains(area)
        crowded = any(abs(spot[0] - q[0]) < 1.8 * unit and abs(spot[1] - q[1]) < 0.9 * unit for q in placed)
        score = (not free, crowded, order)
        if best is None or score < best[0]:
            best = (score, spot)
    placed.append(best[1])
    return best[1]


def legend_handles(entries: list[tuple[str, str, str]]):
    """Legend handles from ``(kind, colour, label)`` with kind 'patch', 'line', 'dashed' or 'marker'."""
    handles = []
    for kind, color, label in entries:
        if kind == "patch":
            handles.append(Patch(facecolor=color, edgecolor=COLORS["obstacle_edge"], label=label))
        elif kind == "hatch":
            handles.append(Patch(facecolor=COLORS["outside"], edgecolor=COLORS["outside_hatch"], hatch="//", label=label))
        elif kind == "dashed":
            handles.append(Line2D([], [], color=color, linewidth=2.0, linestyle="--", label=label))
        elif kind == "marker":
            handles.append(Line2D([], [], color=color, marker="o", linestyle="none", label=label))
        else:
            handles.append(Line2D([], [], color=color, linewidth=2.5, label=label))
    return handles


def add_legend(fig: Figure, handles) -> None:
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncol=min(len(handles), 6),
        fontsize=FONT_PT - 1,
        frameon=False,
        handlelength=1.6,
        columnspacing=1.2,
    )


# -- output ----------------------------------------------------------------------------------------
def save_figure(fig: Figure, path) -> Path:
    """Write ``fig`` to ``path``; the format follows the suffix (.png, .svg or .pdf)."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in SAVE_FORMATS:
        raise ValueError(f"{path}: unsupported picture format {path.suffix!r}; use one of .png, .svg, .pdf")
    with rc_context({"svg.fonttype": "none"}):  # SVG text stays text (searchable, smaller)
        fig.savefig(path, format=fmt, dpi=DPI, facecolor="white")
    return path


def figure_bytes(fig: Figure, fmt: str = "png") -> bytes:
    buf = io.BytesIO()
    with rc_context({"svg.fonttype": "none"}):
        fig.savefig(buf, format=fmt, dpi=DPI, facecolor="white")
    return buf.getvalue()
