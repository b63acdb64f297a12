"""Initial guesses for models that turn in place (the differential-drive robot).

Two families (``KinematicModel.guess_families``):

* ``rotate-translate-rotate``: rotate at the start until the heading points along the chord to
  the anchor (forward) or away from it (reverse), translate straight, rotate to the anchor
  heading; a pure rotation when start and anchor positions coincide;
* ``hermite``: the cubic Hermite curve of :func:`parkmind.ocp.guess.hermite_path` (smooth; the
  robot follows its tangent), plus the in-place rotations its end tangents need.

A path is sampled densely and parametrised by its *progress* ``q = translation + r_eff |turn|``
(``r_eff = max_speed / max_yaw_rate`` [m/rad]), so translation and rotation share one trapezoidal
profile (:func:`parkmind.ocp.guess.speed_profile`) whose cruise keeps both ``|v|`` and
``|omega|`` at ``v_cruise / max_speed`` of their limits. Knots are uniform in time; ``v`` and
``omega`` follow from the progress rate, controls are clipped finite differences.
"""

from __future__ import annotations

import math

import numpy as np

from parkmind.ocp.guess import (
    COLLISION_SPACING,
    GUESS_SPACING,
    T_MIN,
    KnotGuess,
    PathGuess,
    hermite_path,
    path_collision,
    speed_profile,
)

TURN_SPACING = 0.05  # [rad] heading step between dense samples of a rotation
CRUISE_FRACTION = 0.6  # [-] cruise of the guess as a fraction of the speed and yaw-rate limits


def effective_radius(vehicle) -> float:
    """Metres of progress per radian of rotation: ``max_speed / max_yaw_rate``."""
    return vehicle.max_speed / vehicle.max_yaw_rate


def _rotation(pose, target: float) -> np.ndarray:
    """Samples rotating in place from ``pose`` to heading ``target`` (unwrapped, shortest way)."""
    turn = math.remainder(target - pose[2], 2.0 * math.pi)
    count = max(2, int(math.ceil(abs(turn) / TURN_SPACING)) + 1)
    theta = pose[2] + np.linspace(0.0, turn, count)
    return np.column_stack([np.full(count, pose[0]), np.full(count, pose[1]), theta])


def _translation(a, b) -> np.ndarray:
    length = float(np.hypot(b[0] - a[0], b[1] - a[1]))
    count = max(2, int(math.ceil(length / GUESS_SPACING)) + 1)
    u = np.linspace(0.0, 1.0, count)[:, None]
    xy = (1.0 - u) * np.asarray(a[:2]) + u * np.asarray(b[:2])
    return np.column_stack([xy, np.full(count, a[2])])


def _join(*pieces) -> np.ndarray:
    out = [pieces[0]]
    for p in pieces[1:]:
        out.append(p[1:])
    return np.vstack(out)


def rtr_poses(start, anchor, direction: int) -> np.ndarray:
    """Dense poses of the rotate-translate-rotate path (headings unwrapped from the start)."""
    start, anchor = np.asarray(start, dtype=float), np.asarray(anchor, dtype=float)
    chord = anchor[:2] - start[:2]
    if np.hypot(*chord) < 1.0e-6:
        return _rotation(start, anchor[2])
    along = math.atan2(chord[1], chord[0]) + (0.0 if direction > 0 else math.pi)
    first = _rotation(start, along)
    moved = _translation(first[-1], np.array([anchor[0], anchor[1], first[-1, 2]]))
    last = _rotation(moved[-1], anchor[2])
    return _join(first, moved, last)


def hermite_poses(start, anchor, direction: int, vehicle) -> np.ndarray:
    """Dense poses of the Hermite curve (tangent-following) with its end rotations."""
    start, anchor = np.asarray(start, dtype=float), np.asarray(anchor, dtype=float)
    _, poses, _ = hermite_path(start, anchor, direction, 1.0, math.pi / 2)
    # the curve's own tangent at the ends is along the headings; the unwrap may differ by 2 pi
    poses[:, 2] += start[2] - poses[0, 2]
    end = _rotation(poses[-1], anchor[2])
    return _join(poses, end)


def progress(poses: np.ndarray, vehicle) -> tuple[np.ndarray, np.ndarray]:
    """``(q, translation)`` cumulative along ``poses``: progress [m] and translated distance [m]."""
    ds = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    dq = ds + effective_radius(vehicle) * np.abs(np.diff(poses[:, 2]))
    return np.concatenate([[0.0], np.cumsum(dq)]), np.concatenate([[0.0], np.cumsum(ds)])


def _candidate(scene, poses: np.ndarray, direction: int, kind: str) -> PathGuess:
    q, _ = progress(poses, scene.vehicle)
    stride = max(1, int(round(COLLISION_SPACING / GUESS_SPACING)))
    scored = np.vstack([poses[::stride], poses[-1:]])
    return PathGuess(0.0, direction, q, poses, np.zeros(len(q)), path_collision(scene, scored), kind=kind)


def inplace_candidates(scene, start, anchor, direction: int) -> list[PathGuess]:
    """The rotate-translate-rotate and Hermite candidates, best first (least overlap, shortest)."""
    out = [_candidate(scene, rtr_poses(start, anchor, direction), direction, "rotate-translate-rotate")]
    if np.hypot(*(np.asarray(anchor[:2], float) - np.asarray(start[:2], float))) > 1.0e-6:
        out.append(_candidate(scene, hermite_poses(start, anchor, direction, scene.vehicle), direction, "hermite-inplace"))
    out.sort(key=lambda g: (round(g.collision, 6), g.length))
    return out


def inplace_knot_guess(path: PathGuess, N: int, x_init, vehicle, v_nominal: float, accel: float) -> KnotGuess:
    """Resample ``path`` (progress-parametrised) at ``N + 1`` knots uniform in time."""
    x_init = np.asarray(x_init, dtype=float)
    q = path.s
    _, moved = progress(path.poses, vehicle)
    cruise = min(v_nominal, CRUISE_FRACTION * vehicle.max_speed)
    s_prof, rate, time = speed_profile(path.length, 0.0, cruise, accel)
    T = max(float(time[-1]), T_MIN)
    stretch = T / time[-1] if time[-1] > 0 else 1.0
    tk = np.linspace(0.0, T, N + 1)
    qk = np.interp(tk, time * stretch, s_prof)
    qdot = np.interp(qk, s_prof, rate) / stretch
    keep = np.concatenate([[True], np.diff(q) > 1e-12])
    if keep.sum() >= 2:
        dmoved = np.interp(qk, q[keep], np.gradient(moved[keep], q[keep]))
        dtheta = np.interp(qk, q[keep], np.gradient(path.poses[keep, 2], q[keep]))
    else:
        dmoved = dtheta = np.zeros(N + 1)
    vk = path.direction * dmoved * qdot
    wk = dtheta * qdot
    vk[-1] = wk[-1] = 0.0
    X = np.column_stack([np.interp(qk, q, path.poses[:, i]) for i in range(3)] + [vk, wk])
    X[0] = x_init
    dt = T / N
    U = np.column_stack([
        np.clip(np.diff(X[:, 3]) / dt, -vehicle.max_accel, vehicle.max_accel),
        np.clip(np.diff(X[:, 4]) / dt, -vehicle.max_yaw_accel, vehicle.max_yaw_accel),
    ])
    return KnotGuess(X, U, T)
