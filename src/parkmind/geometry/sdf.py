"""A raster signed-distance field of the free space W \\ O, with bilinear interpolation.

Construction (:meth:`SignedDistanceField.from_scene`), on nodes ``origin + (j, i) * resolution``:

1. sign: ``shapely.contains_xy(free_space, nodes)`` (nodes on the boundary count as not free);
2. seeds: the boundary of the free space is sampled every ``SEED_SPACING * resolution`` and each
   sample marks its nearest node; ``scipy.ndimage.distance_transform_edt`` gives every node its
   distance u to the nearest seed node;
3. exact band: nodes with ``u <= EXACT_BAND * resolution`` get the exact shapely distance to the
   boundary (this is where collision margins live).

Error bounds (h = resolution, sd = exact signed distance, which is 1-Lipschitz):

* node values: exact (floating point) wherever ``|sd| <= (EXACT_BAND - 0.83) h``; elsewhere
  ``|u - |sd|| <= h / sqrt(2) + SEED_SPACING * h / 2 = 0.83 h`` (seeds are within h/sqrt(2) of a
  boundary sample, samples within half a spacing of every boundary point);
* bilinear interpolation of a 1-Lipschitz function adds at most ``h / sqrt(2)`` (the weighted
  mean distance to the cell corners is ``<= sqrt(a(1-a) + b(1-b))``);
* hence ``|sdf(x) - sd(x)| <= h / sqrt(2) = 0.71 h`` where the four surrounding nodes are in the
  exact band (in particular wherever ``|sd(x)| <= (EXACT_BAND - 2.3) h``), and
  ``<= (sqrt(2) + SEED_SPACING / 2) h = 1.54 h`` everywhere on the grid. Thin features are not
  lost: the seeds come from the boundary itself, not from the raster.

Outside the grid the field is extrapolated as ``sdf(c) - |x - c|`` with c the nearest grid point,
a lower bound of sd up to the grid error (it is never optimistic about clearance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.ndimage import distance_transform_edt

from parkmind.scene.scene import Scene

SEED_SPACING = 0.25  # [cells] boundary sampling step for the EDT seeds
EXACT_BAND = 6.0  # [cells] nodes whose EDT distance is within this get the exact distance
NEAR_BOUND = 1.0 / math.sqrt(2.0)  # [cells] error bound where the nodes are exact
FAR_BOUND = math.sqrt(2.0) + SEED_SPACING / 2.0  # [cells] error bound everywhere on the grid


@dataclass(frozen=True, eq=False)
class SignedDistanceField:
    """Signed distance to the boundary of the free space: ``values[i, j]`` [m] at the node
    ``origin + (j * resolution, i * resolution)`` (rows = y), positive in free space, negative
    inside obstacles and outside W. See the module docstring for the error bounds."""

    origin: np.ndarray  # (2,) [m] position of node values[0, 0]
    resolution: float  # [m] node spacing
    values: np.ndarray  # (ny, nx) [m]

    # -- construction ----------------------------------------------------------------------------
    @classmethod
    def from_scene(cls, scene: Scene, resolution: float = 0.05, padding: float = 1.0) -> "SignedDistanceField":
        """Field of ``scene.free_space`` on the workspace bounding box grown by ``padding`` [m], node
        spacing ``resolution`` = h [m]. Error vs the exact signed distance: <= 0.71 h within
        ``(EXACT_BAND - 2.3) h`` of the boundary, <= 1.54 h anywhere on the grid."""
        return cls.from_region(scene.free_space, scene.workspace.bounds, resolution=resolution, padding=padding)

    @classmethod
    def from_region(cls, free, bounds, resolution: float = 0.05, padding: float = 1.0) -> "SignedDistanceField":
        """Field of any (multi)polygon ``free`` on ``bounds`` = (minx, miny, maxx, maxy) + ``padding``."""
        if not (math.isfinite(resolution) and resolution > 0.0):
            raise ValueError(f"resolution must be a finite number > 0 [m], got {resolution!r}")
        if not (math.isfinite(padding) and padding >= 0.0):
            raise ValueError(f"padding must be a finite number >= 0 [m], got {padding!r}")
        h = float(resolution)
        minx, miny, maxx, maxy = (float(b) for b in bounds)
        origin = np.array([minx - padding, miny - padding])
        nx = int(math.ceil((maxx + padding - origin[0]) / h)) + 1
        ny = int(math.ceil((maxy + padding - origin[1]) / h)) + 1
        xs = origin[0] + h * np.arange(nx)
        ys = origin[1] + h * np.arange(ny)
        gx, gy = np.meshgrid(xs, ys)

        free = shapely.from_wkb(shapely.to_wkb(free))
        shapely.prepare(free)
        inside = shapely.contains_xy(free, gx, gy)
        boundary = free.boundary
        if boundary.is_empty:  # no free space at all: everything is "deep inside" the obstacles
            return cls(origin, h, np.full((ny, nx), -math.inf))

        samples = shapely.get_coordinates(shapely.segmentize(boundary, SEED_SPACING * h))
        ij = np.rint((samples - origin) / h).astype(int)
        ok = (ij[:, 0] >= 0) & (ij[:, 0] < nx) & (ij[:, 1] >= 0) & (ij[:, 1] < ny)
        seeds = np.zeros((ny, nx), dtype=bool)
        seeds[ij[ok, 1], ij[ok, 0]] = True
        unsigned = distance_transform_edt(~seeds, sampling=h)

        band = unsigned <= EXACT_BAND * h
        pts = shapely.points(gx[band], gy[band])
        unsigned[band] = shapely.distance(pts, boundary)
        values = np.where(inside, unsigned, -unsigned)
        return cls(origin, h, values)

    # -- queries ---------------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.values.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(minx, miny, maxx, maxy) [m] of the node grid."""
        ny, nx = self.values.shape
        return (
            float(self.origin[0]),
            float(self.origin[1]),
            float(self.origin[0] + (nx - 1) * self.resolution),
            float(self.origin[1] + (ny - 1) * self.resolution),
        )

    def _locate(self, xy):
        p = np.asarray(xy, dtype=float)
        if p.shape[-1] != 2:
            raise ValueError(f"points must have shape (..., 2), got {p.shape}")
        minx, miny, maxx, maxy = self.extent
        c = np.stack([np.clip(p[..., 0], minx, maxx), np.clip(p[..., 1], miny, maxy)], axis=-1)
        ny, nx = self.values.shape
        f = (c - self.origin) / self.resolution
        j = np.clip(np.floor(f[..., 0]).astype(int), 0, nx - 2)
        i = np.clip(np.floor(f[..., 1]).astype(int), 0, ny - 2)
        tx, ty = f[..., 0] - j, f[..., 1] - i
        v = self.values
        return p, c, tx, ty, v[i, j], v[i, j + 1], v[i + 1, j], v[i + 1, j + 1]

    def __call__(self, xy) -> np.ndarray:
        """Interpolated signed distance [m] at points ``(..., 2)`` -> ``(...)``."""
        p, c, tx, ty, v00, v10, v01, v11 = self._locate(xy)
        inner = (1 - ty) * ((1 - tx) * v00 + tx * v10) + ty * ((1 - tx) * v01 + tx * v11)
        return inner - np.linalg.norm(p - c, axis=-1)

    def gradient(self, xy) -> np.ndarray:
        """Exact gradient [m/m] of :meth:`__call__` at points ``(..., 2)`` -> ``(..., 2)`` (the
        bilinear interpolant is piecewise smooth: on a cell edge the cell above/right is used)."""
        p, c, tx, ty, v00, v10, v01, v11 = self._locate(xy)
        h = self.resolution
        gx = ((1 - ty) * (v10 - v00) + ty * (v11 - v01)) / h
        gy = ((1 - tx) * (v01 - v00) + tx * (v11 - v10)) / h
        g = np.stack([gx, gy], axis=-1)
        off = p - c
        clamped = off != 0.0
        g = np.where(clamped, 0.0, g)
        norm = np.linalg.norm(off, axis=-1, keepdims=True)
        return g - np.divide(off, norm, out=np.zeros_like(off), where=norm > 0)
