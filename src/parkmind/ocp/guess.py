"""Initial guesses for a segment OCP: single-gear Dubins paths (OMPL) with a speed profile.

Forward: the shortest Dubins path (``ompl.base.DubinsStateSpace(radius)``) from the segment start
to its anchor. Reverse: the forward Dubins path from the anchor back to the start, traversed
backwards (time reversal: same poses, heading unchanged, negative speed). Several turning radii
are tried (``factors x R_min``); the candidate whose sampled footprints overlap the obstacles and
the outside of the workspace least is preferred (ties: the shorter path).

Besides the Dubins paths, one *Hermite* candidate is scored: the cubic Hermite curve from the
start to the anchor position with end tangents along the direction of travel (heading for
forward, heading + pi for reverse), tangent length = the chord. For short moves with a heading
change (the back-and-forth steps of a multi-point turn) the shortest Dubins path is a loop of
about 2 pi R through the walls, while the Hermite curve stays between the two poses; its
curvature may exceed 1/R_min locally (the steering of the guess is clipped) and the OCP repairs
that. It competes on the same score (least overlap, then shortest).

Headings are unwrapped continuously from the start heading, so the guess's end heading is the
anchor heading shifted by the right multiple of 2*pi: the OCP's terminal heading window is
centred on it. Steering follows from the path curvature, ``tan(delta) = L dtheta/dsigma`` with
``sigma`` the signed travelled distance (the same for both gears).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import ompl.base as ob
import shapely

from parkmind.geometry.footprint import footprints

GUESS_SPACING = 0.05  # [m] arc length between dense guess samples
COLLISION_SPACING = 0.25  # [m] arc length between footprints scored for collision
T_MIN = 1.0  # [s] shortest guessed segment duration
OMPL_BOUND = 1.0e4  # [m] SE(2) position bounds handed to OMPL (must contain the local frame)


@dataclass(frozen=True, eq=False)
class PathGuess:
    """A dense single-gear path from the segment start to the anchor."""

    radius: float  # [m] Dubins turning radius used
    direction: int  # +1 forward, -1 reverse
    s: np.ndarray  # (M,) travelled distance from the start [m]
    poses: np.ndarray  # (M, 3) x [m], y [m], unwrapped theta [rad]
    delta: np.ndarray  # (M,) steering angle from the curvature [rad]
    collision: float  # [m^2] summed footprint overlap with O and with R^2 \ W at scored samples
    kind: str = "dubins"  # "dubins" (radius = turning radius) or "hermite" (radius = 0)

    @property
    def label(self) -> str:
        return f"Dubins guess R={self.radius:.2f} m" if self.kind == "dubins" else "Hermite guess"

    @property
    def length(self) -> float:
        return float(self.s[-1])


@dataclass(frozen=True, eq=False)
class KnotGuess:
    """The guess resampled at ``N + 1`` knots uniform in time."""

    X: np.ndarray  # (N + 1, 5) states
    U: np.ndarray  # (N, 2) controls
    T: float  # [s] horizon


def _dubins_samples(start, goal, radius: float, spacing: float) -> np.ndarray:
    space = ob.DubinsStateSpace(radius)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-OMPL_BOUND)
    bounds.setHigh(OMPL_BOUND)
    space.setBounds(bounds)
    a, b, m = space.allocState(), space.allocState(), space.allocState()
    for state, pose in ((a, start), (b, goal)):
        state.setX(float(pose[0]))
        state.setY(float(pose[1]))
        state.setYaw(float(pose[2]))
    length = space.distance(a, b)
    count = max(2, int(math.ceil(length / spacing)) + 1)
    out = np.empty((count, 3))
    for i, frac in enumerate(np.linspace(0.0, 1.0, count)):
        space.interpolate(a, b, float(frac), m)
        out[i] = (m.getX(), m.getY(), m.getYaw())
    out[0], out[-1] = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    return out


def dubins_path(start, anchor, direction: int, radius: float, wheelbase: float, max_steer: float, spacing: float = GUESS_SPACING):
    """Dense ``(s, poses, delta)`` of the single-gear Dubins path from ``start`` to ``anchor``
    (each ``(x, y, theta)``), driven in ``direction`` (+1/-1) with turning radius ``radius`` [m]."""
    start = np.asarray(start, dtype=float)
    anchor = np.asarray(anchor, dtype=float)
    if direction > 0:
        poses = _dubins_samples(start, anchor, radius, spacing)
    else:
        poses = _dubins_samples(anchor, start, radius, spacing)[::-1].copy()
    theta = np.unwrap(poses[:, 2])
    theta += 2.0 * math.pi * round((start[2] - theta[0]) / (2.0 * math.pi))
    theta[0] = start[2]
    poses[:, 2] = theta
    ds = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    s = np.concatenate([[0.0], np.cumsum(ds)])
    if s[-1] > 1e-9 and len(s) > 2:
        sigma = direction * s
        keep = np.concatenate([[True], np.diff(sigma) != 0.0])
        curvature = np.gradient(theta[keep], sigma[keep])
        curvature = np.interp(s, s[keep], curvature)
        delta = np.clip(np.arctan(wheelbase * curvature), -max_steer, max_steer)
    else:
        delta = np.zeros(len(s))
    return s, poses, delta


def hermite_path(start, anchor, direction: int, wheelbase: float, max_steer: float, spacing: float = GUESS_SPACING):
    """Dense ``(s, poses, delta)`` of the cubic Hermite curve from ``start`` to ``anchor`` with end
    tangents along the direction of travel (see module docstring)."""
    start = np.asarray(start, dtype=float)
    anchor = np.asarray(anchor, dtype=float)
    chord = float(np.hypot(*(anchor[:2] - start[:2])))
    sgn = 1.0 if direction > 0 else -1.0
    m0 = sgn * chord * np.array([math.cos(start[2]), math.sin(start[2])])
    m1 = sgn * chord * np.array([math.cos(anchor[2]), math.sin(anchor[2])])
    count = max(8, int(math.ceil(2.0 * chord / spacing)) + 1)
    u = np.linspace(0.0, 1.0, count)[:, None]
    h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
    xy = h00 * start[:2] + h10 * m0 + h01 * anchor[:2] + h11 * m1
    d = (6 * u**2 - 6 * u) * start[:2] + (3 * u**2 - 4 * u + 1) * m0 + (-6 * u**2 + 6 * u) * anchor[:2] + (3 * u**2 - 2 * u) * m1
    theta = np.arctan2(sgn * d[:, 1], sgn * d[:, 0])
    theta[0], theta[-1] = start[2], anchor[2]
    theta = np.unwrap(theta)
    theta += 2.0 * math.pi * round((start[2] - theta[0]) / (2.0 * math.pi))
    poses = np.column_stack([xy, theta])
    ds = np.hypot(np.diff(xy[:, 0]), np.diff(xy[:, 1]))
    s = np.concatenate([[0.0], np.cumsum(ds)])
    keep = np.concatenate([[True], ds > 1e-12])
    if keep.sum() > 2:
        curvature = np.interp(s, s[keep], np.gradient(theta[keep], sgn * s[keep]))
        delta = np.clip(np.arctan(wheelbase * curvature), -max_steer, max_steer)
    else:
        delta = np.zeros(len(s))
    return s, poses, delta


def path_collision(scene, poses: np.ndarray) -> float:
    """Summed overlap area of the footprints at ``poses`` with the obstacles and outside W. [m^2]"""
    fps = footprints(scene.vehicle, poses)
    out = shapely.area(shapely.difference(fps, scene.workspace))
    if scene.obstacles:
        out = out + shapely.area(shapely.intersection(fps, scene.obstacle_union))
    return float(np.sum(out))


def path_candidates(scene, start, anchor, direction: int, factors=(1.0, 1.3, 1.8), hermite: bool = True) -> list[PathGuess]:
    """Dubins candidates for radii ``factors x R_min`` (plus the Hermite candidate), best first
    (least collision, then shortest)."""
    vehicle = scene.vehicle
    out = []
    for factor in factors:
        radius = float(factor) * vehicle.min_turning_radius
        s, poses, delta = dubins_path(start, anchor, direction, radius, vehicle.wheelbase, vehicle.max_steer)
        stride = max(1, int(round(COLLISION_SPACING / GUESS_SPACING)))
        scored = np.vstack([poses[::stride], poses[-1:]])
        out.append(PathGuess(radius, direction, s, poses, delta, path_collision(scene, scored)))
    if hermite and np.hypot(*(np.asarray(anchor[:2], float) - np.asarray(start[:2], float))) > 1e-6:
        s, poses, delta = hermite_path(start, anchor, direction, vehicle.wheelbase, vehicle.max_steer)
        stride = max(1, int(round(COLLISION_SPACING / GUESS_SPACING)))
        scored = np.vstack([poses[::stride], poses[-1:]])
        out.append(PathGuess(0.0, direction, s, poses, delta, path_collision(scene, scored), kind="hermite"))
    out.sort(key=lambda g: (round(g.collision, 6), g.length))
    return out


def speed_profile(length: float, v_start: float, v_cruise: float, accel: float, samples: int = 400):
    """Trapezoidal speed over distance: from ``v_start`` up to (at most) ``v_cruise`` with
    ``accel`` and down to rest at ``length``. Returns ``(s, speed, time)`` arrays (speed >= 0)."""
    S = max(float(length), 0.0)
    s = np.linspace(0.0, S, samples)
    v_peak = min(v_cruise, math.sqrt(max(0.5 * (v_start**2 + 2.0 * accel * S), 0.0)))
    v0 = min(v_start, v_peak)
    s1 = (v_peak**2 - v0**2) / (2.0 * accel)
    s2 = max(S - v_peak**2 / (2.0 * accel), s1)
    t1 = (v_peak - v0) / accel
    t2 = t1 + ((s2 - s1) / v_peak if v_peak > 0 else 0.0)
    v_up = np.sqrt(v0**2 + 2.0 * accel * np.minimum(s, s1))
    v_down = np.sqrt(np.maximum(2.0 * accel * (S - s), 0.0))
    speed = np.where(s <= s1, v_up, np.where(s <= s2, v_peak, np.minimum(v_down, v_peak)))
    time = np.where(
        s <= s1,
        (v_up - v0) / accel,
        np.where(s <= s2, t1 + (s - s1) / max(v_peak, 1e-12), t2 + (v_peak - np.minimum(v_down, v_peak)) / accel),
    )
    return s, speed, time


def knot_guess(path: PathGuess, N: int, x_init, vehicle, v_nominal: float, accel: float) -> KnotGuess:
    """Resample ``path`` at ``N + 1`` knots uniform in time along a trapezoidal speed profile.

    Knot 0 is exactly ``x_init``; controls are finite differences clipped to the actuator limits."""
    x_init = np.asarray(x_init, dtype=float)
    v_start = max(0.0, path.direction * x_init[3])
    s_prof, speed, time = speed_profile(path.length, v_start, min(v_nominal, vehicle.max_speed), accel)
    T = max(float(time[-1]), T_MIN)
    stretch = T / time[-1] if time[-1] > 0 else 1.0  # slow the profile down to last T_MIN
    tk = np.linspace(0.0, T, N + 1)
    sk = np.interp(tk, time * stretch, s_prof)
    vk = np.interp(sk, s_prof, speed) * (path.direction / stretch)
    vk[-1] = 0.0
    X = np.column_stack(
        [np.interp(sk, path.s, path.poses[:, i]) for i in range(3)] + [vk, np.interp(sk, path.s, path.delta)]
    )
    X[0] = x_init
    dt = T / N
    U = np.column_stack(
        [
            np.clip(np.diff(X[:, 3]) / dt, -vehicle.max_accel, vehicle.max_accel),
            np.clip(np.diff(X[:, 4]) / dt, -vehicle.max_steer_rate, vehicle.max_steer_rate),
        ]
    )
    return KnotGuess(X, U, T)
