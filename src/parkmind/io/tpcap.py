"""TPCAP case files (Trajectory Planning Competition for Automated Parking, 2022).

A case is one vector of numbers, comma separated (a row; line breaks are accepted as
separators too, so a column vector also reads; a trailing comma is ignored)::

    x0, y0, theta0, xf, yf, thetaf,          # start and goal of the rear-axle midpoint [m, m, rad]
    m,                                       # number of obstacles (integer >= 0)
    n_1, ..., n_m,                           # vertex count of each obstacle (integers >= 3)
    x, y, x, y, ...                          # all vertices, obstacle 1 first, in the file's order

Obstacles may be nonconvex; their vertex order is kept, and ``obstacles[i]`` of the scene is
the i-th obstacle of the file. The vehicle is the ``tpcap`` preset.

TPCAP files carry no workspace, so one is derived: the axis-aligned bounding box of the start
and goal footprints, grown by :data:`WORKSPACE_MARGIN` on every side. The organisers' demo
reader bounds the planning region by the start and goal *reference points* +-8 m; growing the
*footprints* by the same 8 m gives a superset of that region (every path that is feasible in the
demo region stays feasible here) whatever the headings, and keeps the start and goal at least
8 m from the box edge. Obstacles may extend beyond the box or lie outside it: they are kept
unchanged, since W \\ O clips them anyway.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np

from parkmind.errors import SceneFormatError
from parkmind.geometry.footprint import footprint_corners
from parkmind.io.files import read_text
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset

WORKSPACE_MARGIN = 8.0  # [m] around the bounding box of the start and goal footprints
POSE_FIELDS = ("x0", "y0", "theta0", "xf", "yf", "thetaf")
_SEPARATOR = re.compile(r",|\r\n|\n|\r")


def tpcap_workspace(start, goal, *, margin: float = WORKSPACE_MARGIN) -> list[list[float]]:
    """Counter-clockwise box (world frame) around the ``tpcap`` footprints of two poses
    ``(x, y, theta)``, grown by ``margin`` [m]."""
    corners = footprint_corners(vehicle_preset("tpcap"), np.array([start, goal], dtype=float)).reshape(-1, 2)
    x0, y0 = corners.min(axis=0) - margin
    x1, y1 = corners.max(axis=0) + margin
    return [[float(x0), float(y0)], [float(x1), float(y0)], [float(x1), float(y1)], [float(x0), float(y1)]]


def parse_tpcap(text: str, *, source: str | None = None, name: str = "tpcap") -> Scene:
    """Parse the text of a TPCAP case into a :class:`Scene` (family ``"tpcap"``)."""
    if not text.strip():
        raise SceneFormatError(
            "is empty; a TPCAP case is one line of comma-separated numbers (x0, y0, theta0, xf, yf, thetaf, m, ...)",
            source=source,
        )
    tokens = [t.strip() for t in _SEPARATOR.split(text.strip().rstrip(",").rstrip())]  # a trailing comma is fine
    reader = _Values(tokens, source)
    if len(tokens) < 7:
        raise SceneFormatError(
            f"has only {len(tokens)} value(s); a TPCAP case starts with 7 (x0, y0, theta0, xf, yf, thetaf, m)",
            source=source,
        )
    pose_values = [reader.number(field) for field in POSE_FIELDS]
    start, goal = pose_values[:3], pose_values[3:]
    m = reader.count("obstacle count m", minimum=0)
    if reader.remaining < m:
        raise SceneFormatError(
            f"declares {m} obstacles but only {reader.remaining} value(s) follow; check the obstacle count",
            source=source,
            field="obstacle count m",
        )
    counts = [reader.count(f"vertex_counts[{i}]", minimum=3) for i in range(m)]
    needed = 2 * sum(counts)
    if m == 0 and reader.remaining:
        raise SceneFormatError(
            f"too many values: the case declares no obstacles (m = 0) but {reader.remaining} value(s) follow; "
            "check the obstacle count",
            source=source,
            field="obstacle count m",
        )
    if reader.remaining != needed:
        detail = "too few" if reader.remaining < needed else "too many"
        raise SceneFormatError(
            f"{detail} vertex values: the counts {counts} declare {sum(counts)} vertices = {needed} numbers, "
            f"but {reader.remaining} follow; check the obstacle count and the vertex counts",
            source=source,
            field="vertices",
        )
    obstacles = []
    for i, n in enumerate(counts):
        obstacles.append(
            [[reader.number(f"obstacles[{i}]", f"vertex {j} {axis}") for axis in "xy"] for j in range(n)]
        )
    return Scene.build(
        name=name,
        workspace=tpcap_workspace(start, goal),
        obstacles=obstacles,
        start=start,
        goal=goal,
        vehicle=vehicle_preset("tpcap"),
        family="tpcap",
        params={"workspace_margin": WORKSPACE_MARGIN},
        description=f"TPCAP 2022 case {name}: {m} obstacle(s); workspace = start/goal footprint box "
        f"+ {WORKSPACE_MARGIN:g} m",
        source=source,
    )


def read_tpcap_csv(path: str | os.PathLike) -> Scene:
    """Load a TPCAP case file; the scene is named after the file stem (``Case1``)."""
    return parse_tpcap(read_text(path, kind="TPCAP case CSV"), source=str(path), name=Path(path).stem)


class _Values:
    """Sequential reader over the tokens, with messages naming field and 1-based position."""

    def __init__(self, tokens: list[str], source: str | None):
        self.tokens, self.source, self.pos = tokens, source, 0

    @property
    def remaining(self) -> int:
        return len(self.tokens) - self.pos

    def number(self, field: str, what: str = "") -> float:
        token = self.tokens[self.pos]
        self.pos += 1
        where = f"{what} (value #{self.pos} of the file)" if what else f"value #{self.pos} of the file"
        if not token:
            raise SceneFormatError(f"{where} is empty; two separators in a row?", source=self.source, field=field)
        try:
            value = float(token)
        except ValueError:
            raise SceneFormatError(f"{where} is not a number: {token!r}", source=self.source, field=field) from None
        if not math.isfinite(value):
            raise SceneFormatError(f"{where} is not finite: {token!r}", source=self.source, field=field)
        return value

    def count(self, field: str, *, minimum: int) -> int:
        value = self.number(field)
        if value != int(value) or value < minimum:
            raise SceneFormatError(
                f"value #{self.pos} of the file must be an integer >= {minimum}, got {self.tokens[self.pos - 1]!r}",
                source=self.source,
                field=field,
            )
        return int(value)
