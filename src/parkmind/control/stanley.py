"""Discrete Stanley steering law for forward and reverse driving.

Conventions: headings counter-clockwise, steering ``delta > 0`` turns left in forward driving
(``theta' = v tan(delta) / L``). The cross-track error ``e`` [m] of the law's reference point is
positive when that point lies LEFT of the path, seen in the direction of travel; the heading
error is ``theta_e = wrap(theta_ref - theta)`` [rad] (the reversed direction of travel
``theta + pi`` differs from ``theta_ref + pi`` by the same angle). ``u = max(|v|, softening)``.

Forward (reference point: front axle, projected on the reference's front-axle path)::

    delta = delta_ff + theta_e - atan(k e / u)

The heading error steers the front wheel parallel to the path and the cross-track term back
onto it: to first order ``e' = -k e`` (Hoffmann et al., 2007). ``delta_ff`` is the reference
steering at the projection; with it the law is exact on curved paths (the car on the reference
gives ``delta = delta_ref``). Projecting the front axle on the *front-axle* path matters: on the
rear-axle path a car that tracks a circle of radius R with its front axle would run
``R - sqrt(R^2 - L^2)`` (0.73 m for the sedan at R = 5 m) inside with its rear axle.

Reverse (reference point: rear axle, on the rear-axle path). The rear axle moves along the body
axis, so the car can only turn its direction of travel ``psi = theta + pi`` through
``psi' = -|v| tan(delta) / L``; the signs of both terms flip::

    delta = delta_ff - (g_h theta_e - atan(k e / u))

Linearised about the path (``e' = -u theta_e``, ``theta_e' = (u / L)(delta - delta_ff)``) the
closed loop is ``e'' + (g_h u / L) e' + (k u / L) e = 0``: stable for any ``g_h, k > 0``. With
the paper's ``k = 0.8`` and ``g_h = 1`` (plain Stanley) the damping ratio
``zeta = (g_h / 2) sqrt(u / (k L))`` at 0.3 m/s for the sedan is only 0.19 (a 0.3 m offset
overshoots by 0.16 m and settles in 47 s); the default ``reverse_heading_gain`` is 4
(zeta = 0.74: 2 % overshoot, settles in 12 s).
"""

from __future__ import annotations

import math

from parkmind.scene.pose import wrap_angle


def stanley_steering(
    *,
    direction: int,
    cross_track: float,
    theta: float,
    theta_ref: float,
    speed: float,
    gain: float,
    softening: float,
    delta_ff: float = 0.0,
    reverse_heading_gain: float = 1.0,
) -> float:
    """Unsaturated Stanley steering command [rad] (see module docstring for every sign).

    ``direction`` +1 forward (``cross_track`` of the front axle) or -1 reverse (of the rear
    axle); ``speed`` [m/s] magnitude or signed (its magnitude is used); ``gain`` k [1/s];
    ``softening`` [m/s]; ``delta_ff`` [rad] feed-forward steering.
    """
    u = max(abs(speed), softening)
    heading_error = wrap_angle(theta_ref - theta)
    track = math.atan(gain * cross_track / u)
    if direction > 0:
        return delta_ff + heading_error - track
    return delta_ff - (reverse_heading_gain * heading_error - track)
