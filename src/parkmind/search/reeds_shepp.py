"""Reeds–Shepp shortest paths (Reeds & Shepp 1990) with their segment words, plus OMPL's distance.

OMPL's ``ReedsSheppStateSpace`` gives the optimal *length* fast (about 2-4 us per call from
Python, used for the search heuristic by :class:`OmplReedsShepp`), but its Python binding does
not expose the segment types and lengths of the path, which the analytic expansion needs to
sample the curve and to know the steering and gear of every piece. :func:`reeds_shepp_path`
therefore re-implements the same word set: the 48 candidate words of the paper's formulas 8.1-8.11
(CSC, CCC, CCCC, CCSC, CCSCC and their time-flip / reflection / backwards variants), in the
formulation of OMPL's ``ReedsSheppStateSpace.cpp`` including its corrections of the paper's
typos in 8.3/8.4 and 8.11. The tests check it against OMPL's distance on random poses and check
that every reconstructed path ends exactly at its goal.

Conventions: poses ``(x, y, theta)`` [m, m, rad]; ``radius`` [m] is the minimum turning radius.
A path is a tuple of :class:`RSSegment` ``(kind, length)`` with ``kind`` in ``'L'`` (counter-
clockwise when driving forward), ``'R'``, ``'S'`` and a *signed* length [m]: positive forward,
negative reverse. Driving ``L`` backwards turns clockwise (the steering is what is left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

PI = math.pi
HALF_PI = 0.5 * math.pi
TWO_PI = 2.0 * math.pi
ZERO = 10.0 * 2.220446049250313e-16  # [-] OMPL's tolerance on the sign tests (normalised lengths)
MIN_SEGMENT = 1e-10  # [-] normalised segments shorter than this are dropped from a path

# Segment words of OMPL's reedsSheppPathType table, same indices.
WORDS: tuple[str, ...] = (
    "LRL", "RLR", "LRLR", "RLRL", "LRSL", "RLSR", "LSRL", "RSLR", "LRSR", "RLSL",
    "RSRL", "LSLR", "LSR", "RSL", "LSL", "RSR", "LRSLR", "RLSRL",
)


@dataclass(frozen=True, slots=True)
class RSSegment:
    """One piece of a Reeds–Shepp path: ``kind`` 'L', 'R' or 'S', signed ``length`` [m]."""

    kind: str
    length: float  # [m], > 0 forward, < 0 reverse

    @property
    def curvature_sign(self) -> int:
        """+1 for 'L', -1 for 'R', 0 for 'S' (the steering side, independent of the gear)."""
        return {"L": 1, "R": -1, "S": 0}[self.kind]


@dataclass(frozen=True, slots=True)
class RSPath:
    """A Reeds–Shepp path in metres; ``length`` is the sum of ``|segment.length|``."""

    segments: tuple[RSSegment, ...]
    radius: float  # [m]

    @property
    def length(self) -> float:
        return sum(abs(s.length) for s in self.segments)

    @property
    def word(self) -> str:
        return "".join(s.kind for s in self.segments)


# -- helpers of the formulas (normalised: radius 1) ---------------------------------------------
def _mod2pi(x: float) -> float:
    """OMPL's mod2pi: fmod into (-2pi, 2pi) then into [-pi, pi]."""
    v = math.fmod(x, TWO_PI)
    if v < -PI:
        v += TWO_PI
    elif v > PI:
        v -= TWO_PI
    return v


def _polar(x: float, y: float) -> tuple[float, float]:
    return math.hypot(x, y), math.atan2(y, x)


def _tau_omega(u: float, v: float, xi: float, eta: float, phi: float) -> tuple[float, float]:
    delta = _mod2pi(u - v)
    a = math.sin(u) - math.sin(delta)
    b = math.cos(u) - math.cos(delta) - 1.0
    t1 = math.atan2(eta * a - xi * b, xi * a + eta * b)
    t2 = 2.0 * (math.cos(delta) - math.cos(v) - math.cos(u)) + 3.0
    tau = _mod2pi(t1 + PI) if t2 < 0.0 else _mod2pi(t1)
    return tau, _mod2pi(tau - u + v - phi)


def _lp_sp_lp(x, y, phi):  # formula 8.1
    u, t = _polar(x - math.sin(phi), y - 1.0 + math.cos(phi))
    if t >= -ZERO:
        v = _mod2pi(phi - t)
        if v >= -ZERO:
            return t, u, v
    return None


def _lp_sp_rp(x, y, phi):  # formula 8.2
    u1, t1 = _polar(x + math.sin(phi), y - 1.0 - math.cos(phi))
    u1 = u1 * u1
    if u1 >= 4.0:
        u = math.sqrt(u1 - 4.0)
        t = _mod2pi(t1 + math.atan2(2.0, u))
        v = _mod2pi(t - phi)
        if t >= -ZERO and v >= -ZERO:
            return t, u, v
    return None


def _lp_rm_l(x, y, phi):  # formulas 8.3 / 8.4 (corrected)
    u1, theta = _polar(x - math.sin(phi), y - 1.0 + math.cos(phi))
    if u1 <= 4.0:
        u = -2.0 * math.asin(0.25 * u1)
        t = _mod2pi(theta + 0.5 * u + PI)
        v = _mod2pi(phi - t + u)
        if t >= -ZERO and u <= ZERO:
            return t, u, v
    return None


def _lp_rup_lum_rm(x, y, phi):  # formula 8.7
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho = 0.25 * (2.0 + math.hypot(xi, eta))
    if rho <= 1.0:
        u = math.acos(rho)
        t, v = _tau_omega(u, -u, xi, eta, phi)
        if t >= -ZERO and v <= ZERO:
            return t, u, v
    return None


def _lp_rum_lum_rp(x, y, phi):  # formula 8.8
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho = (20.0 - xi * xi - eta * eta) / 16.0
    if 0.0 <= rho <= 1.0:
        u = -math.acos(rho)
        if u >= -HALF_PI:
            t, v = _tau_omega(u, u, xi, eta, phi)
            if t >= -ZERO and v >= -ZERO:
                return t, u, v
    return None


def _lp_rm_sm_lm(x, y, phi):  # formula 8.9
    rho, theta = _polar(x - math.sin(phi), y - 1.0 + math.cos(phi))
    if rho >= 2.0:
        r = math.sqrt(rho * rho - 4.0)
        u = 2.0 - r
        t = _mod2pi(theta + math.atan2(r, -2.0))
        v = _mod2pi(phi - HALF_PI - t)
        if t >= -ZERO and u <= ZERO and v <= ZERO:
            return t, u, v
    return None


def _lp_rm_sm_rm(x, y, phi):  # formula 8.10
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho, theta = _polar(-eta, xi)
    if rho >= 2.0:
        t = theta
        u = 2.0 - rho
        v = _mod2pi(t + HALF_PI - phi)
        if t >= -ZERO and u <= ZERO and v <= ZERO:
            return t, u, v
    return None


def _lp_rm_s_lm_rp(x, y, phi):  # formula 8.11 (corrected)
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho, _ = _polar(xi, eta)
    if rho >= 2.0:
        u = 4.0 - math.sqrt(rho * rho - 4.0)
        if u <= ZERO:
            t = _mod2pi(math.atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
            v = _mod2pi(t - phi)
            if t >= -ZERO and v >= -ZERO:
                return t, u, v
    return None


def _candidates(x: float, y: float, phi: float):
    """Yield ``(word index, normalised signed lengths)`` of every admissible candidate."""
    # the four symmetric variants: identity, time-flip, reflection, time-flip + reflection
    variants = ((x, y, phi, 1.0, 0), (-x, y, -phi, -1.0, 0), (x, -y, -phi, 1.0, 1), (-x, -y, phi, -1.0, 1))
    for fn, base in ((_lp_sp_lp, 14), (_lp_sp_rp, 12)):  # CSC
        for vx, vy, vp, sign, refl in variants:
            r = fn(vx, vy, vp)
            if r is not None:
                yield base + refl, tuple(sign * q for q in r)
    xb = x * math.cos(phi) + y * math.sin(phi)
    yb = x * math.sin(phi) - y * math.cos(phi)
    back = ((xb, yb, phi, 1.0, 0), (-xb, yb, -phi, -1.0, 0), (xb, -yb, -phi, 1.0, 1), (-xb, -yb, phi, -1.0, 1))
    for vx, vy, vp, sign, refl in variants:  # CCC
        r = _lp_rm_l(vx, vy, vp)
        if r is not None:
            yield refl, tuple(sign * q for q in r)
    for vx, vy, vp, sign, refl in back:
        r = _lp_rm_l(vx, vy, vp)
        if r is not None:
            t, u, v = r
            yield refl, (sign * v, sign * u, sign * t)
    for vx, vy, vp, sign, refl in variants:  # CCCC
        r = _lp_rup_lum_rm(vx, vy, vp)
        if r is not None:
            t, u, v = r
            yield 2 + refl, (sign * t, sign * u, -sign * u, sign * v)
        r = _lp_rum_lum_rp(vx, vy, vp)
        if r is not None:
            t, u, v = r
            yield 2 + refl, (sign * t, sign * u, sign * u, sign * v)
    for fn, base in ((_lp_rm_sm_lm, 4), (_lp_rm_sm_rm, 8)):  # CCSC
        for vx, vy, vp, sign, refl in variants:
            r = fn(vx, vy, vp)
            if r is not None:
                t, u, v = r
                yield base + refl, (sign * t, -sign * HALF_PI, sign * u, sign * v)
    for fn, base in ((_lp_rm_sm_lm, 6), (_lp_rm_sm_rm, 10)):  # CCSC backwards: CSCC
        for vx, vy, vp, sign, refl in back:
            r = fn(vx, vy, vp)
            if r is not None:
                t, u, v = r
                yield base + refl, (sign * v, sign * u, -sign * HALF_PI, sign * t)
    for vx, vy, vp, sign, refl in variants:  # CCSCC
        r = _lp_rm_s_lm_rp(vx, vy, vp)
        if r is not None:
            t, u, v = r
            yield 16 + refl, (sign * t, -sign * HALF_PI, sign * u, -sign * HALF_PI, sign * v)


def _local(q0: Sequence[float], q1: Sequence[float], radius: float) -> tuple[float, float, float]:
    dx, dy = q1[0] - q0[0], q1[1] - q0[1]
    c, s = math.cos(q0[2]), math.sin(q0[2])
    return (c * dx + s * dy) / radius, (-s * dx + c * dy) / radius, q1[2] - q0[2]


def _to_path(index: int, lengths, radius: float) -> RSPath:
    segs = tuple(RSSegment(kind, q * radius) for kind, q in zip(WORDS[index], lengths) if abs(q) > MIN_SEGMENT)
    return RSPath(segs, float(radius))


def _check_radius(radius: float) -> None:
    if not (math.isfinite(radius) and radius > 0.0):
        raise ValueError(f"turning radius must be a finite number > 0 [m], got {radius!r}")


def reeds_shepp_path(q0: Sequence[float], q1: Sequence[float], radius: float) -> RSPath:
    """The shortest Reeds–Shepp path from pose ``q0`` to pose ``q1`` with turning ``radius`` [m]."""
    _check_radius(radius)
    x, y, phi = _local(q0, q1, radius)
    best, best_len = None, math.inf
    for index, lengths in _candidates(x, y, phi):
        total = sum(abs(q) for q in lengths)
        if total < best_len:
            best, best_len = (index, lengths), total
    if best is None:  # cannot happen: CSC always has a solution; keep a clear failure anyway
        raise RuntimeError(f"no Reeds-Shepp word found for the local goal ({x}, {y}, {phi})")
    return _to_path(*best, radius)


def reeds_shepp_paths(q0: Sequence[float], q1: Sequence[float], radius: float,
                     limit: int | None = None) -> list[RSPath]:
    """All admissible candidate paths of the 48 words, shortest first (the first is
    :func:`reeds_shepp_path`); candidates of equal length and word are listed once. ``limit``
    keeps only the shortest ones. The analytic expansion tries several: in tight spaces the
    shortest one often collides while a slightly longer one does not."""
    _check_radius(radius)
    x, y, phi = _local(q0, q1, radius)
    cands = sorted(((sum(abs(q) for q in lengths), n, index, lengths)
                    for n, (index, lengths) in enumerate(_candidates(x, y, phi))), key=lambda c: (c[0], c[1]))
    out: list[RSPath] = []
    seen: set[tuple[int, float]] = set()
    for total, _, index, lengths in cands:
        tag = (index, round(total, 9))
        if tag in seen:
            continue
        seen.add(tag)
        out.append(_to_path(index, lengths, radius))
        if limit is not None and len(out) >= limit:
            break
    return out


def reeds_shepp_length(q0: Sequence[float], q1: Sequence[float], radius: float) -> float:
    """Length [m] of the shortest Reeds–Shepp path (pure Python; see :class:`OmplReedsShepp`)."""
    return reeds_shepp_path(q0, q1, radius).length


class OmplReedsShepp:
    """OMPL's Reeds–Shepp distance with preallocated states (the fast path for heuristics)."""

    def __init__(self, radius: float):
        from ompl import base as ob

        _check_radius(radius)
        self.radius = float(radius)
        self._space = ob.ReedsSheppStateSpace(self.radius)
        self._a = self._space.allocState()
        self._b = self._space.allocState()

    def distance(self, q0: Sequence[float], q1: Sequence[float]) -> float:
        """Length [m] of the shortest Reeds–Shepp path from ``q0`` to ``q1``."""
        a, b = self._a, self._b
        a.setX(q0[0])
        a.setY(q0[1])
        a.setYaw(q0[2])
        b.setX(q1[0])
        b.setY(q1[1])
        b.setYaw(q1[2])
        return self._space.distance(a, b)

    def distances_to(self, poses, goal: Sequence[float]) -> list[float]:
        """Lengths [m] from each pose of ``poses`` (iterable of (x, y, theta)) to ``goal``."""
        space, a, b = self._space, self._a, self._b
        b.setX(goal[0])
        b.setY(goal[1])
        b.setYaw(goal[2])
        out = []
        for x, y, th in poses:
            a.setX(x)
            a.setY(y)
            a.setYaw(th)
            out.append(space.distance(a, b))
        return out
