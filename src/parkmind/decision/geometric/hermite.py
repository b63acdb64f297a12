"""The segment OCP's Hermite guess, batched: cubic Hermite curves between many pose pairs.

:func:`parkmind.ocp.guess.hermite_path` is the OCP's own candidate (one curve per call): the
cubic Hermite curve from the start to the anchor position with end tangents along the direction
of travel (heading for forward, heading + pi for reverse), tangent length = the chord. For short
back-and-forth steps, where the shortest Dubins path is a loop, the OCP starts from it. This
module evaluates the same curve for arrays of pairs (numpy) for the decider's screen; the exact
test uses the OCP's function itself.

Conventions: poses ``(N, 3)`` (x [m], y [m], theta [rad]); ``direction`` +1 / -1.
"""

from __future__ import annotations

import numpy as np


def sample(a: np.ndarray, b: np.ndarray, direction: int, fractions: np.ndarray):
    """Poses ``(N, K, 3)`` at curve parameters ``fractions`` (K,), the chord-sum length ``(N,)``
    [m] and the largest absolute curvature ``(N,)`` [1/m] over the samples."""
    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.atleast_2d(np.asarray(b, dtype=float))
    a, b = np.broadcast_arrays(a, b)
    sgn = 1.0 if direction > 0 else -1.0
    chord = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])[:, None]  # (N, 1)
    m0 = sgn * chord * np.stack([np.cos(a[:, 2]), np.sin(a[:, 2])], axis=-1)  # (N, 2)
    m1 = sgn * chord * np.stack([np.cos(b[:, 2]), np.sin(b[:, 2])], axis=-1)
    u = np.asarray(fractions, dtype=float)[None, :, None]  # (1, K, 1)
    h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
    p0, p1 = a[:, None, :2], b[:, None, :2]
    xy = h00 * p0 + h10 * m0[:, None] + h01 * p1 + h11 * m1[:, None]
    d1 = (6 * u**2 - 6 * u) * p0 + (3 * u**2 - 4 * u + 1) * m0[:, None] + (-6 * u**2 + 6 * u) * p1 + (3 * u**2 - 2 * u) * m1[:, None]
    d2 = (12 * u - 6) * p0 + (6 * u - 4) * m0[:, None] + (-12 * u + 6) * p1 + (6 * u - 2) * m1[:, None]
    theta = np.arctan2(sgn * d1[..., 1], sgn * d1[..., 0])
    speed = np.hypot(d1[..., 0], d1[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        curvature = np.abs(d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]) / np.maximum(speed, 1e-12) ** 3
    poses = np.concatenate([xy, theta[..., None]], axis=-1)
    seg = np.hypot(*np.diff(xy, axis=1).transpose(2, 0, 1))
    length = seg.sum(axis=1)
    return poses, length, np.nanmax(curvature, axis=1)
