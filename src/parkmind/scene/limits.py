"""Documented limits on scene input, so that no number or size can crash or stall a layer below.

Checked by :meth:`parkmind.scene.Scene.build` (every scene reader: JSON, TPCAP CSV, the web API)
before any geometry is built; a violation is a :class:`~parkmind.errors.SceneFormatError`
naming the field. See docs/scene-format.md ("Limits").

* sizes: at most :data:`MAX_POLYGON_VERTICES` vertices per polygon, :data:`MAX_TOTAL_VERTICES`
  in the whole scene and :data:`MAX_OBSTACLES` obstacles (the exact geometry, the convex
  decomposition and the OCP's collision rows grow with them);
* coordinates: world coordinates within ``±MAX_COORDINATE`` (float precision of the local
  frame), a workspace at most :data:`MAX_EXTENT` across, and every obstacle vertex within
  :data:`MAX_EXTENT` of the workspace's bounding box (coordinates relative to the scene);
* angles: headings within ``±MAX_ANGLE`` rad (a heading of 1e308 rad has no meaningful value
  modulo 2 pi); smaller ones are used as given (every layer compares headings modulo 2 pi).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from parkmind.errors import SceneFormatError

MAX_POLYGON_VERTICES = 5_000  # [-] vertices of one polygon (workspace or obstacle)
MAX_TOTAL_VERTICES = 20_000  # [-] vertices of all polygons of a scene
MAX_OBSTACLES = 2_000  # [-] obstacles of a scene
MAX_COORDINATE = 1.0e11  # [m] |x|, |y| of any world coordinate (float spacing there: 1.5e-5 m)
MAX_EXTENT = 1.0e4  # [m] workspace width / height; obstacles within this of the workspace box
MAX_ANGLE = 1.0e3  # [rad] |theta| of a pose


def check_sizes(workspace: Any, obstacles: Any, *, source: str | None = None) -> None:
    """Vertex and obstacle counts (before anything is converted)."""
    if len(obstacles) > MAX_OBSTACLES:
        raise SceneFormatError(f"has {len(obstacles)} obstacles; at most {MAX_OBSTACLES} are accepted "
                               "(merge small ones)", source=source, field="obstacles")
    total = 0
    for field, poly in [("workspace", workspace), *((f"obstacles[{i}]", o) for i, o in enumerate(obstacles))]:
        n = len(poly) if hasattr(poly, "__len__") else 0
        if n > MAX_POLYGON_VERTICES:
            raise SceneFormatError(f"has {n} vertices; at most {MAX_POLYGON_VERTICES} per polygon are accepted "
                                   "(simplify it, e.g. with shapely's simplify)", source=source, field=field)
        total += n
    if total > MAX_TOTAL_VERTICES:
        raise SceneFormatError(f"the scene has {total} vertices; at most {MAX_TOTAL_VERTICES} are accepted",
                               source=source, field="obstacles")


def check_extent(workspace_world: np.ndarray, obstacles_world: list[np.ndarray], poses: dict[str, tuple],
                 *, source: str | None = None) -> None:
    """Coordinates in range, relative to the scene, and headings in range (world frame arrays)."""
    for field, pts in [("workspace", workspace_world), *((f"obstacles[{i}]", o) for i, o in enumerate(obstacles_world))]:
        if pts.size and np.max(np.abs(pts)) > MAX_COORDINATE:
            raise SceneFormatError(f"has a coordinate beyond ±{MAX_COORDINATE:g} m", source=source, field=field)
    lo, hi = workspace_world.min(axis=0), workspace_world.max(axis=0)
    size = hi - lo
    if np.max(size) > MAX_EXTENT:
        raise SceneFormatError(f"is {np.max(size):.6g} m across; at most {MAX_EXTENT:g} m are accepted",
                               source=source, field="workspace")
    for i, pts in enumerate(obstacles_world):
        if pts.size and (np.any(pts < lo - MAX_EXTENT) or np.any(pts > hi + MAX_EXTENT)):
            raise SceneFormatError(f"lies more than {MAX_EXTENT:g} m outside the workspace", source=source,
                                   field=f"obstacles[{i}]")
    for field, pose in poses.items():
        theta = pose[2]
        if not math.isfinite(theta) or abs(theta) > MAX_ANGLE:
            raise SceneFormatError(f"heading {float(theta)!r} rad is beyond ±{MAX_ANGLE:g} rad; give it in [-pi, pi]",
                                   source=source, field=field)
