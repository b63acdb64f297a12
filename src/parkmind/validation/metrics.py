"""Planning-quality metrics of the paper's §IV ("Evaluation metrics"), per trajectory.

Definitions (exact; see ``docs/validation.md``):

* arc length: ``s`` is the cumulative chord length ``hypot(dx, dy)`` between consecutive knots
  of the reference point (planner-agnostic; for OCP knots it equals the arc length to O(ds^3));
* direction of a knot: ``sign(v)`` if ``|v| > V_MOVING`` else 0 (stationary);
  ``gear_shifts`` = number of sign changes in the sequence of non-zero knot directions;
* gear-consistent portions: the trajectory is cut at each gear shift, at the last knot before
  the first knot of the new direction (the cusp), which starts the next portion;
* curvature: the kinematic model's (``KinematicModel.curvature_source``). The car
  (``source="steering"``): ``kappa = tan(delta) / L`` at the knots, the curvature the bicycle
  steers. The differential-drive robot (``source="heading"``): ``kappa_k = wrap(dtheta_k) / ds_k``
  per *translating* interval (mean ``|v|`` of its two knots above ``V_MOVING`` and
  ``ds_k > S_EPS``), placed at the interval midpoint; rotations in place have no curvature and are
  skipped (their residual numerical drift, ``ds_k`` of micrometres, would otherwise dominate);
* ``in_place_rotation_deg``: for models that turn in place, the heading change on the intervals
  that do not translate, summed as ``|wrap(dtheta_k)|`` [deg]; 0 for the car;
* ``mean_abs_curvature`` = ``integral |kappa| ds / integral ds``: trapezoid rule over the knots
  (steering) or the piecewise-constant interval curvatures (heading); 0 if the path has no length;
* ``max_abs_dcurvature_ds``: in each portion, ``kappa(s)`` (linear between samples; of several
  samples at the same ``s`` the first is kept) is resampled on the grid ``s_j = j * DS_GRID``,
  ``j = 0 .. floor(S / DS_GRID)`` (S = portion length; the remainder < DS_GRID is dropped) and
  differentiated with ``numpy.gradient(kappa_j, DS_GRID)``: central differences
  ``(kappa_{j+1} - kappa_{j-1}) / (2 DS_GRID)`` inside, one-sided ``(kappa_1 - kappa_0) / DS_GRID``
  and ``(kappa_J - kappa_{J-1}) / DS_GRID`` at the ends; portions shorter than DS_GRID are
  skipped; the maximum of ``|dkappa/ds|`` over all portions (0 if none);
* terminal errors: between the last knot and the scene's goal (distance [m], wrapped |dtheta| [deg]).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np

from parkmind.kinematics import model_for
from parkmind.scene.pose import wrap_angle
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory

V_MOVING = 0.01  # [m/s] |v| at or below this counts as standing still (gear shifts)
DS_GRID = 0.10  # [m] arc-length grid spacing for dkappa/ds
S_EPS = 1e-9  # [m] knots closer than this in arc length count as the same s


@dataclass(frozen=True, slots=True)
class Metrics:
    gear_shifts: int  # [-]
    mean_abs_curvature: float  # [1/m]
    max_abs_dcurvature_ds: float  # [1/m^2]
    terminal_position_error: float  # [m]
    terminal_heading_error_deg: float  # [deg]
    path_length: float  # [m]
    duration: float  # [s]
    in_place_rotation_deg: float = 0.0  # [deg] heading change while not translating (robots)

    def to_dict(self) -> dict:
        return asdict(self)


def knot_directions(v: np.ndarray, v_moving: float = V_MOVING) -> np.ndarray:
    """+1 / -1 / 0 per knot (see module docstring)."""
    v = np.asarray(v, dtype=float)
    return np.where(np.abs(v) > v_moving, np.sign(v), 0.0).astype(int)


def gear_shift_count(v: np.ndarray, v_moving: float = V_MOVING) -> int:
    d = knot_directions(v, v_moving)
    d = d[d != 0]
    return int(np.count_nonzero(np.diff(d))) if len(d) > 1 else 0


def portions(v: np.ndarray, v_moving: float = V_MOVING) -> list[tuple[int, int]]:
    """Gear-consistent portions as inclusive knot ranges ``(first, last)``; consecutive portions
    share the cusp knot."""
    d = knot_directions(v, v_moving)
    moving = np.flatnonzero(d != 0)
    cuts = [int(moving[j + 1]) - 1 for j in range(len(moving) - 1) if d[moving[j + 1]] != d[moving[j]]]
    bounds = [0, *cuts, len(v) - 1]
    return [(bounds[j], bounds[j + 1]) for j in range(len(bounds) - 1)]


def _max_dkappa_ds(s: np.ndarray, kappa: np.ndarray, ds: float) -> float:
    """max |dkappa/ds| of one portion from samples (s non-decreasing)."""
    keep = np.concatenate([[True], np.diff(s) > S_EPS])
    s, kappa = s[keep], kappa[keep]
    length = s[-1] - s[0]
    if len(s) < 2 or length < ds:
        return 0.0
    grid = s[0] + ds * np.arange(int(math.floor(length / ds + 1e-9)) + 1)
    k = np.interp(grid, s, kappa)
    return float(np.max(np.abs(np.gradient(k, ds))))


def compute_metrics(
    trajectory: Trajectory,
    scene: Scene,
    *,
    source: Literal["auto", "steering", "heading"] = "auto",
    v_moving: float = V_MOVING,
    ds_grid: float = DS_GRID,
) -> Metrics:
    """The §IV planning-quality metrics of one trajectory (definitions in the module docstring)."""
    tr = trajectory
    if source == "auto":
        source = model_for(scene.vehicle).curvature_source
    if source not in ("steering", "heading"):
        raise ValueError(f"source must be 'auto', 'steering' or 'heading', got {source!r}")
    n = len(tr)
    if n == 0:
        raise ValueError("cannot compute metrics of an empty trajectory")
    seg_ds = np.hypot(np.diff(tr.x), np.diff(tr.y))
    s = np.concatenate([[0.0], np.cumsum(seg_ds)])
    length = float(s[-1])

    translating = (seg_ds > S_EPS) & (0.5 * (np.abs(tr.v[:-1]) + np.abs(tr.v[1:])) > v_moving)
    if source == "steering":
        kappa = model_for(scene.vehicle).curvature(tr, scene.vehicle)  # the car: tan(delta) / L
        abs_int = float(np.sum(0.5 * (np.abs(kappa[:-1]) + np.abs(kappa[1:])) * seg_ds))
    else:
        moving = translating
        kap_int = np.zeros(n - 1)
        kap_int[moving] = wrap_angle(np.diff(tr.theta))[moving] / seg_ds[moving]
        abs_int = float(np.sum(np.abs(kap_int) * seg_ds))
    mean_abs = abs_int / length if length > S_EPS else 0.0

    peak = 0.0
    for a, b in portions(tr.v, v_moving):
        if source == "steering":
            ps, pk = s[a : b + 1], kappa[a : b + 1]
        else:
            idx = np.arange(a, b)[translating[a:b]]
            ps, pk = 0.5 * (s[idx] + s[idx + 1]), kap_int[idx]
        if len(ps) >= 2:
            peak = max(peak, _max_dkappa_ds(ps, pk, ds_grid))

    rotation = 0.0
    if n > 1 and model_for(scene.vehicle).turns_in_place:
        rotation = float(np.degrees(np.sum(np.abs(wrap_angle(np.diff(tr.theta)))[~translating])))
    goal = scene.goal
    return Metrics(
        gear_shifts=gear_shift_count(tr.v, v_moving),
        mean_abs_curvature=mean_abs,
        max_abs_dcurvature_ds=peak,
        terminal_position_error=float(math.hypot(tr.x[-1] - goal.x, tr.y[-1] - goal.y)),
        terminal_heading_error_deg=float(math.degrees(abs(wrap_angle(tr.theta[-1] - goal.theta)))),
        path_length=length,
        duration=tr.duration,
        in_place_rotation_deg=rotation,
    )
