"""Time parametrisation of a piece path into a dynamically consistent :class:`Trajectory`.

The path is a list of constant-steering pieces (:mod:`parkmind.search.pieces`). Steering cannot
jump, so every steering change between two pieces is one of two *transitions*:

* ``"stop"``: the vehicle brakes to rest at the switch point, turns the wheels in place at the
  steering-rate limit (v = 0, so the geometry is unchanged) and drives on. The trajectory follows
  the searched arcs exactly (poses in closed form).
* ``"rolling"``: the curvature is blended linearly in arc length over a window of length
  ``d <= blend_length`` centred on the switch point, at a speed capped to
  ``v_w = max_steer_rate * d / (L * |kappa_2 - kappa_1|)`` so that the steering rate stays within
  its limit (|d delta / ds| <= L |dkappa| / d). The heading change over the window is the same as
  without the blend; the path moves sideways by about ``|dkappa| d^2 / 24`` and the heading by at
  most ``|dkappa| d / 8`` mid-window, so the geometry differs slightly from the searched one and
  must be re-checked (the planner does; see :mod:`parkmind.search.hybrid_astar`).

Gear changes and the goal are always full stops; the steering needed by the next gear is set at
rest. The trajectory starts at rest with ``delta = 0``.

Speed profile per run (a stretch driven without stopping): knots every <= ``knot_spacing`` metres
(and at every window edge); speed caps ``max_speed`` and ``v_w`` in the windows, 0 at both ends; a
forward and a backward pass enforce ``|v_{k+1}^2 - v_k^2| <= 2 max_accel ds``. Between knots the
acceleration is constant: ``dt = 2 ds / (v_k + v_{k+1})``, ``a = (v_{k+1} - v_k) / dt`` (exact for
v^2 linear in s), and ``steer_rate = (delta_{k+1} - delta_k) / dt``.

Dynamic consistency: knot poses are either the exact arcs (no window in the run) or the RK4
integration of the stored zero-order-hold controls with substeps <= ``INTEGRATION_STEP``; either
way re-integrating knot k with its controls reaches knot k+1 to ~1e-9 m.

Segments: ``Trajectory.segment`` numbers the gears (0, 1, ...); the knot at a gear change is the
start of the later gear.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from parkmind.scene.vehicle import VehicleParams
from parkmind.search.pieces import Piece, advance
from parkmind.trajectory import Trajectory

INTEGRATION_STEP = 0.01  # [s] largest RK4 substep of the rolling-transition integration
STANDSTILL = 1e-3  # [s] duration of the two-knot trajectory of an empty path


@dataclass(frozen=True, slots=True)
class Limits:
    """Actuation limits used by the time parametrisation."""

    speed: float  # [m/s]
    accel: float  # [m/s^2]
    steer_rate: float  # [rad/s]
    wheelbase: float  # [m]

    @classmethod
    def of(cls, vehicle: VehicleParams, speed: float | None = None) -> "Limits":
        v = vehicle.max_speed if speed is None else min(float(speed), vehicle.max_speed)
        return cls(v, vehicle.max_accel, vehicle.max_steer_rate, vehicle.wheelbase)


class _Knots:
    """Growing knot table; controls of a row act from that knot to the next."""

    def __init__(self, pose: np.ndarray, delta: float):
        self.rows: list[list[float]] = []  # t, x, y, theta, v, delta, a, steer_rate, segment
        self.t = 0.0
        self.pose = np.asarray(pose, dtype=float)
        self.delta = float(delta)
        self.v = 0.0

    def add(self, dt: float, a: float, rate: float, gear: int) -> None:
        """Append the current state as a knot whose controls last ``dt``."""
        self.rows.append([self.t, *self.pose, self.v, self.delta, a, rate, gear])
        self.t += dt

    def steer_in_place(self, target: float, lim: Limits, gear: int) -> None:
        change = target - self.delta
        if change == 0.0:
            return
        dt = abs(change) / lim.steer_rate
        self.add(dt, 0.0, change / dt, gear)
        self.delta = float(target)

    def finish(self) -> Trajectory:
        if not self.rows:  # nothing to drive: stand still for one knot interval
            self.add(STANDSTILL, 0.0, 0.0, 0)
        last = self.rows[-1]
        rows = self.rows + [[self.t, *self.pose, self.v, self.delta, last[6], last[7], last[8]]]  # controls repeat
        arr = np.array(rows, dtype=float)
        cols = {name: arr[:, i] for i, name in enumerate(("t", "x", "y", "theta", "v", "delta", "a", "steer_rate"))}
        return Trajectory(**cols, segment=arr[:, 8].astype(int))


def _run_profile(pieces: Sequence[Piece], lim: Limits, knot_spacing: float, blend_length: float):
    """Arc-length knots ``s``, speed magnitudes ``v`` and curvatures ``kappa`` of one run driven
    without stopping (windows at its internal switches), rest to rest."""
    lengths = np.array([p.length for p in pieces])
    kap = np.array([p.curvature for p in pieces])
    ends = np.cumsum(lengths)
    # windows: (centre, half-width, kappa before, kappa after, speed cap)
    windows = []
    for j in range(len(pieces) - 1):
        d = min(blend_length, lengths[j], lengths[j + 1])
        dk = abs(kap[j + 1] - kap[j])
        cap = lim.speed if dk == 0.0 else min(lim.speed, lim.steer_rate * d / (lim.wheelbase * dk))
        windows.append((ends[j], 0.5 * d, kap[j], kap[j + 1], cap))
    breaks = [0.0, float(ends[-1])]
    for c, hw, *_ in windows:
        breaks += [c - hw, c + hw]
    breaks = np.unique(np.clip(breaks, 0.0, ends[-1]))
    s = [breaks[:1]]
    for a, b in zip(breaks[:-1], breaks[1:]):
        n = max(1, int(math.ceil((b - a) / knot_spacing - 1e-9)))
        s.append(a + (b - a) * np.arange(1, n + 1) / n)
    s = np.concatenate(s)
    if len(s) == 2:  # rest to rest needs an intermediate knot (v > 0 there)
        s = np.array([s[0], 0.5 * (s[0] + s[1]), s[1]])
    # curvature: piecewise constant, linear inside the windows
    kappa = kap[np.minimum(np.searchsorted(ends, s, side="left"), len(pieces) - 1)]
    cap = np.full(len(s), lim.speed)
    for c, hw, k0, k1, vmax in windows:
        inside = (s >= c - hw - 1e-12) & (s <= c + hw + 1e-12)
        if hw > 0.0:
            kappa[inside] = k0 + (k1 - k0) * np.clip((s[inside] - (c - hw)) / (2.0 * hw), 0.0, 1.0)
        cap[inside] = np.minimum(cap[inside], vmax)
    cap[0] = cap[-1] = 0.0
    v2 = cap**2
    ds = np.diff(s)
    for k in range(1, len(s)):  # forward pass: acceleration
        v2[k] = min(v2[k], v2[k - 1] + 2.0 * lim.accel * ds[k - 1])
    for k in range(len(s) - 2, -1, -1):  # backward pass: braking
        v2[k] = min(v2[k], v2[k + 1] + 2.0 * lim.accel * ds[k])
    return s, np.sqrt(v2), kappa


def _rk4_interval(z: list[float], a: float, rate: float, dt: float, wheelbase: float) -> list[float]:
    """Integrate ``[x, y, theta, v, delta]`` over ``dt`` with constant ``(a, rate)`` (scalar RK4)."""
    n = max(1, int(math.ceil(dt / INTEGRATION_STEP)))
    h = dt / n

    def f(q):
        return (q[3] * math.cos(q[2]), q[3] * math.sin(q[2]), q[3] * math.tan(q[4]) / wheelbase, a, rate)

    q = list(z)
    for _ in range(n):
        k1 = f(q)
        k2 = f([q[i] + 0.5 * h * k1[i] for i in range(5)])
        k3 = f([q[i] + 0.5 * h * k2[i] for i in range(5)])
        k4 = f([q[i] + h * k3[i] for i in range(5)])
        q = [q[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(5)]
    return q


def _drive_run(kn: _Knots, pieces: Sequence[Piece], lim: Limits, knot_spacing: float, blend_length: float,
               gear: int) -> None:
    direction = pieces[0].direction
    s, v, kappa = _run_profile(pieces, lim, knot_spacing, blend_length)
    delta = np.arctan(lim.wheelbase * kappa)
    ds = np.diff(s)
    dt = 2.0 * ds / (v[:-1] + v[1:])
    acc = (v[1:] - v[:-1]) / dt
    rate = (delta[1:] - delta[:-1]) / dt
    kn.steer_in_place(float(delta[0]), lim, gear)
    exact = len(pieces) == 1
    if exact:
        poses = advance(kn.pose, direction * s, pieces[0].curvature)
    for k in range(len(ds)):
        kn.v, kn.delta = direction * float(v[k]), float(delta[k])
        kn.add(float(dt[k]), direction * float(acc[k]), float(rate[k]), gear)
        if exact:
            kn.pose = poses[k + 1]
        else:
            z = _rk4_interval([*kn.pose, kn.v, kn.delta], direction * float(acc[k]), float(rate[k]), float(dt[k]),
                              lim.wheelbase)
            kn.pose = np.array(z[:3])
    kn.v, kn.delta = 0.0, float(delta[-1])


def gear_groups(pieces: Sequence[Piece]) -> list[list[int]]:
    """Indices of the pieces of each gear (maximal runs of equal direction)."""
    groups: list[list[int]] = []
    for i, p in enumerate(pieces):
        if groups and pieces[groups[-1][-1]].direction == p.direction:
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


def time_parametrize(
    start,
    pieces: Sequence[Piece],
    limits: Limits,
    *,
    knot_spacing: float = 0.1,
    rolling: Sequence[bool] | None = None,
    blend_length: float = 0.5,
    start_steer: float = 0.0,
    first_gear: int = 0,
) -> Trajectory:
    """Trajectory driving ``pieces`` from ``start`` (see the module docstring).

    ``rolling[i]`` (default all False = stop) chooses the transition between piece i and i+1 when
    both are in the same gear; it is ignored at gear changes. Consecutive pieces must differ in
    gear or steering (see :func:`parkmind.search.pieces.merge_pieces`).
    """
    kn = _Knots(np.asarray(start, dtype=float), start_steer)
    roll = [False] * max(0, len(pieces) - 1) if rolling is None else list(rolling)
    for g, group in enumerate(gear_groups(pieces)):
        run = [group[0]]
        for i in group[1:]:
            if roll[i - 1]:
                run.append(i)
            else:
                _drive_run(kn, [pieces[j] for j in run], limits, knot_spacing, blend_length, first_gear + g)
                run = [i]
        _drive_run(kn, [pieces[j] for j in run], limits, knot_spacing, blend_length, first_gear + g)
    return kn.finish()

