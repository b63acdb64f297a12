"""The scene of eq. (1): workspace W, obstacles O, start and goal poses, vehicle.

Scenes live in a *local* frame: :meth:`Scene.build` takes world coordinates and, when the scene
is far from the origin (any coordinate beyond ``LOCAL_FRAME_THRESHOLD``), subtracts an integer
origin so that every numeric computation (shapely, CasADi) runs on small numbers. ``origin``
records the world position of the local (0, 0); :meth:`to_world` maps back. Integer origins make
the shift exact in floating point for coordinates up to about 1e15 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import Any, Mapping, Sequence

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.ops import unary_union

from parkmind.errors import CollisionError, SceneFormatError
from parkmind.scene import limits
from parkmind.scene.pose import Pose
from parkmind.scene.vehicle import VehicleParams

LOCAL_FRAME_THRESHOLD = 1.0e3  # [m] beyond this, the scene is shifted to a local frame


def parse_polygon(coords: Any, *, field: str, source: str | None = None, origin=(0.0, 0.0)) -> Polygon:
    """Check raw coordinates (a sequence of ``[x, y]``) and return a simple polygon.

    Raises :class:`SceneFormatError` naming ``field`` (e.g. ``obstacles[2]``) and the vertex index
    for non-numeric, NaN/inf, too few vertices, zero area or self-intersection.
    """
    if not isinstance(coords, Sequence) or isinstance(coords, (str, bytes)):
        raise SceneFormatError("must be a list of [x, y] vertices", source=source, field=field)
    pts: list[tuple[float, float]] = []
    for i, v in enumerate(coords):
        if not isinstance(v, Sequence) or isinstance(v, (str, bytes)) or len(v) != 2:
            raise SceneFormatError(f"vertex {i} must be [x, y], got {v!r}", source=source, field=field)
        try:
            x, y = float(v[0]), float(v[1])
        except (TypeError, ValueError):
            raise SceneFormatError(f"vertex {i} has a non-numeric coordinate: {v!r}", source=source, field=field) from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise SceneFormatError(f"vertex {i} is not finite: {v!r}", source=source, field=field)
        pts.append((x - origin[0], y - origin[1]))
    if len(pts) >= 2 and pts[0] == pts[-1]:
        pts.pop()  # closed ring given explicitly
    if len(pts) < 3:
        raise SceneFormatError(f"needs at least 3 vertices, got {len(pts)}", source=source, field=field)
    arr = np.asarray(pts)
    if np.linalg.matrix_rank(arr[1:] - arr[0], tol=1e-9) < 2:
        raise SceneFormatError("has zero area (collinear vertices)", source=source, field=field)
    poly = Polygon(pts)
    if not poly.is_valid:
        reason = shapely.is_valid_reason(poly)
        raise SceneFormatError(
            f"is not a simple polygon ({reason}); check the vertex order", source=source, field=field
        )
    if poly.area <= 1e-12:
        raise SceneFormatError("has zero area (collinear vertices)", source=source, field=field)
    return poly


def parse_pose(value: Any, *, field: str, source: str | None = None, origin=(0.0, 0.0)) -> Pose:
    """Check a raw ``[x, y, theta]`` and return a local-frame :class:`Pose`."""
    if not isinstance(value, Sequence) or isinstance(value, (str, bytes)) or len(value) != 3:
        raise SceneFormatError(f"must be [x, y, theta] (metres, radians), got {value!r}", source=source, field=field)
    try:
        x, y, th = (float(v) for v in value)
    except (TypeError, ValueError):
        raise SceneFormatError(f"has a non-numeric entry: {value!r}", source=source, field=field) from None
    if not all(math.isfinite(v) for v in (x, y, th)):
        raise SceneFormatError(f"is not finite: {value!r}", source=source, field=field)
    return Pose(x - origin[0], y - origin[1], th)


def choose_origin(points: np.ndarray) -> tuple[float, float]:
    """Integer local-frame origin for world points ``(M, 2)``: (0, 0) near the origin, else the
    rounded lower-left corner of their bounding box."""
    pts = np.asarray(points, dtype=float)
    if pts.size == 0 or not np.all(np.isfinite(pts)) or np.max(np.abs(pts)) <= LOCAL_FRAME_THRESHOLD:
        return (0.0, 0.0)
    return (float(np.floor(pts[:, 0].min())), float(np.floor(pts[:, 1].min())))


@dataclass(frozen=True, eq=False)
class Scene:
    """A parking task. All geometry is in the local frame (see module docstring)."""

    name: str
    workspace: Polygon
    obstacles: tuple[Polygon, ...]
    start: Pose
    goal: Pose
    vehicle: VehicleParams
    family: str = "custom"
    params: Mapping[str, float] = field(default_factory=dict)
    origin: tuple[float, float] = (0.0, 0.0)  # [m] world position of the local (0, 0)
    description: str = ""
    source: str | None = None

    # -- construction --------------------------------------------------------------------------
    @classmethod
    def build(
        cls,
        *,
        name: str,
        workspace: Any,
        obstacles: Any,
        start: Any,
        goal: Any,
        vehicle: VehicleParams,
        family: str = "custom",
        params: Mapping[str, float] | None = None,
        description: str = "",
        source: str | None = None,
        check: bool = True,
    ) -> "Scene":
        """Build a scene from raw world coordinates, validating everything with precise messages.

        ``check`` also verifies that the start and goal footprints lie inside W and clear of O
        (raises :class:`CollisionError`).
        """
        if not isinstance(obstacles, Sequence) or isinstance(obstacles, (str, bytes)):
            raise SceneFormatError("must be a list of polygons", source=source, field="obstacles")
        try:
            raw = np.array([[float(c) for c in v] for v in workspace], dtype=float)
            origin = choose_origin(raw) if raw.ndim == 2 and raw.shape[1] == 2 else (0.0, 0.0)
        except (TypeError, ValueError):
            origin = (0.0, 0.0)  # parse_polygon reports the problem precisely
        limits.check_sizes(workspace, obstacles, source=source)
        ws = parse_polygon(workspace, field="workspace", source=source, origin=origin)
        obs = tuple(
            parse_polygon(o, field=f"obstacles[{i}]", source=source, origin=origin) for i, o in enumerate(obstacles)
        )
        start_pose = parse_pose(start, field="start", source=source, origin=origin)
        goal_pose = parse_pose(goal, field="goal", source=source, origin=origin)
        shift = np.asarray(origin)
        limits.check_extent(np.asarray(ws.exterior.coords) + shift, [np.asarray(o.exterior.coords) + shift for o in obs],
                            {"start": start_pose.as_array(), "goal": goal_pose.as_array()}, source=source)
        scene = cls(
            name=str(name),
            workspace=ws,
            obstacles=obs,
            start=start_pose,
            goal=goal_pose,
            vehicle=vehicle,
            family=family,
            params=MappingProxyType(dict(params or {})),
            origin=origin,
            description=description,
            source=source,
        )
        if check:
            scene.check_task()
        return scene

    # -- derived geometry ----------------------------------------------------------------------
    @cached_property
    def obstacle_union(self) -> Polygon:
        return unary_union(self.obstacles) if self.obstacles else Polygon()

    @cached_property
    def free_space(self):
        """W \\ O (may be a MultiPolygon)."""
        return self.workspace.difference(self.obstacle_union) if self.obstacles else self.workspace

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self.workspace.bounds

    def pose_violations(self, pose: Pose) -> list[str]:
        """Why ``pose`` is not in C_free (empty list if it is)."""
        from parkmind.geometry.footprint import footprint

        fp = footprint(self.vehicle, pose)
        problems = []
        if not self.workspace.contains(fp):
            out = fp.difference(self.workspace).area
            problems.append(f"footprint leaves the workspace ({out:.3f} m^2 outside)")
        for i, obstacle in enumerate(self.obstacles):
            if fp.intersects(obstacle):
                overlap = fp.intersection(obstacle).area
                problems.append(f"footprint overlaps obstacles[{i}] ({overlap:.3f} m^2)")
        return problems

    def check_task(self) -> None:
        """Raise :class:`CollisionError` if the start or goal footprint is not in C_free."""
        for label, pose in (("start", self.start), ("goal", self.goal)):
            problems = self.pose_violations(pose)
            if problems:
                where = f"{self.source}: " if self.source else ""
                world = self.to_world(pose)
                raise CollisionError(
                    f"{where}{label} pose ({world.x:.3f}, {world.y:.3f}, {world.theta:.3f}) is not collision-free: "
                    + "; ".join(problems)
                    + ". Move the pose or the obstacle."
                )

    # -- frames ----------------------------------------------------------------------------------
    def to_world(self, pose: Pose) -> Pose:
        return Pose(pose.x + self.origin[0], pose.y + self.origin[1], pose.theta)

    def to_local(self, pose: Pose) -> Pose:
        return Pose(pose.x - self.origin[0], pose.y - self.origin[1], pose.theta)

    def world_xy(self, xy) -> np.ndarray:
        """Local ``(..., 2)`` coordinates to world."""
        return np.asarray(xy, dtype=float) + np.asarray(self.origin)
