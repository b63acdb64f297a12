"""The reference path of the tracking controller: gear segments and nearest-point search.

Gear segments. Interval ``k -> k+1`` of the reference :class:`~parkmind.trajectory.Trajectory`
has direction ``sign(v_k + v_{k+1})`` when its mean speed exceeds ``V_MOVING`` (the validator's
threshold); otherwise, if the reference point moved more than ``S_EPS``, the sign of its
displacement along the heading; otherwise 0 (standing). Standing intervals join the preceding run
(the first run if they lead). A gear segment is a maximal run of one direction; consecutive
segments share the cusp knot. For a reference that passes through ``v = 0`` at each cusp this
equals :func:`parkmind.validation.metrics.portions`; the displacement fallback also handles a
reference whose speed jumps from +v to -v between two knots. Runs shorter than
``MIN_SEGMENT_LENGTH`` are merged into their neighbours (no stop for a sub-millimetre wiggle). With
``split_at_stops`` a gear segment is also cut where the reference stops without changing gear
(the simulator's default, ``ControllerParams.stop_at_reference_stops``).

Paths. Each segment keeps its knots with zero-length chords removed (the first of equal knots is
kept), the rear-axle arc length ``s`` and, for forward segments, the front-axle path
``p + L (cos theta, sin theta)`` (the Stanley reference point in forward driving).

Nearest point. :meth:`SegmentPath.project` searches the chords from a *progress index* forward
over ``window`` metres of arc length and never goes back, so a path that passes near itself
cannot make the projection jump ahead or back. Before the first and beyond the last knot the
end chords are extended (the along-track coordinate can be < 0 or > the segment length).
Cross-track error ``e`` is positive when the point lies to the LEFT of the direction of travel.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from parkmind.scene.pose import wrap_angle
from parkmind.trajectory import Trajectory

V_MOVING = 0.01  # [m/s] same threshold as the validator's gear-shift count
S_EPS = 1e-9  # [m] displacement below which an interval is standing still
MIN_SEGMENT_LENGTH = 1e-3  # [m] shorter gear runs are merged into their neighbours
CHORD_EPS = 1e-6  # [m] chords shorter than this are dropped (OCP cusps repeat a knot up to ~1e-6 m apart)


def interval_directions(ref: Trajectory) -> np.ndarray:
    """+1 / -1 / 0 per knot interval (see module docstring). ``(K-1,)`` int"""
    v_mean = 0.5 * (ref.v[:-1] + ref.v[1:])
    dx, dy = np.diff(ref.x), np.diff(ref.y)
    th = ref.theta[:-1] + 0.5 * wrap_angle(np.diff(ref.theta))
    along = dx * np.cos(th) + dy * np.sin(th)
    moved = np.hypot(dx, dy) > S_EPS
    geo = np.where(moved & (np.abs(along) > S_EPS), np.sign(along), 0.0)
    d = np.where(np.abs(v_mean) > V_MOVING, np.sign(v_mean), geo)
    return d.astype(int)


def _runs(d: np.ndarray, stop: np.ndarray | None = None) -> list[tuple[int, int, int]]:
    """Maximal runs ``(first_interval, last_interval, direction)`` with zeros absorbed; with
    ``stop`` (per interval: it starts at a reference stop) a run is also cut before such an
    interval once the run has moved."""
    d = d.copy()
    nz = np.flatnonzero(d)
    if len(nz) == 0:
        return []
    cut_here = np.zeros(len(d), dtype=bool)
    if stop is not None:
        cut_here = stop & (d != 0)
        cut_here[: nz[0] + 1] = False
    d[: nz[0]] = d[nz[0]]
    for k in range(nz[0] + 1, len(d)):  # standing intervals join the preceding run
        if d[k] == 0:
            d[k] = d[k - 1]
    cuts = np.flatnonzero((np.diff(d) != 0) | cut_here[1:]) + 1
    starts = np.concatenate([[0], cuts])
    ends = np.concatenate([cuts - 1, [len(d) - 1]])
    return [(int(a), int(b), int(d[a])) for a, b in zip(starts, ends)]


def gear_segments(
    ref: Trajectory, min_length: float = MIN_SEGMENT_LENGTH, *, split_at_stops: bool = False
) -> list[tuple[int, int, int]]:
    """Gear segments as inclusive knot ranges ``(first, last, direction)``; consecutive segments
    share the cusp knot. Empty if the reference never moves.

    ``split_at_stops`` also cuts a gear segment where the reference stops without changing gear
    (a knot with ``|v| <= V_MOVING`` between moving intervals; typically the reference steers at
    standstill there), so that the executed run stops and steers there too.
    """
    if len(ref) < 2:
        return []
    d = interval_directions(ref)
    stop = (np.abs(ref.v[:-1]) <= V_MOVING) if split_at_stops else None
    chord = np.hypot(np.diff(ref.x), np.diff(ref.y))
    runs = _merge_short_runs(_runs(d, stop), chord, stop, min_length)
    return [(a, b + 1, direction) for a, b, direction in runs]


def _merge_short_runs(runs: list[tuple[int, int, int]], chord: np.ndarray, stop: np.ndarray | None,
                      min_length: float) -> list[tuple[int, int, int]]:
    """Merge the shortest run below ``min_length`` into its neighbours until none is left (or one
    run): a run is absorbed by the preceding run (a leading one by the following run), and the
    preceding and following runs join when they have the same direction and no reference stop
    separates them. A linked list of runs with a heap of the short ones: O(K log K) for K
    intervals (a reference of 2e5 knots that wiggles by sub-millimetre steps used to take
    quadratic time re-scanning all runs per merge)."""
    cum = np.concatenate([[0.0], np.cumsum(chord)])
    first = [r[0] for r in runs]
    last = [r[1] for r in runs]
    direction = [r[2] for r in runs]
    n = len(runs)
    prev, nxt = list(range(-1, n - 1)), [*range(1, n), -1]
    alive = [True] * n

    def length(i: int) -> float:
        return float(cum[last[i] + 1] - cum[first[i]])

    def remove(i: int) -> None:
        alive[i] = False
        if prev[i] >= 0:
            nxt[prev[i]] = nxt[i]
        if nxt[i] >= 0:
            prev[nxt[i]] = prev[i]

    heap = [(length(i), first[i], i) for i in range(n) if length(i) < min_length]
    heapq.heapify(heap)
    count = n
    while heap and count > 1:
        size, start, i = heapq.heappop(heap)
        if not alive[i] or start != first[i] or size != length(i):
            continue  # stale entry: the run grew or was absorbed
        before, after = prev[i], nxt[i]
        if before >= 0:  # absorbed by the preceding run, which may join the following one
            last[before] = last[i]
            remove(i)
            count -= 1
            grown = before
            if after >= 0 and direction[after] == direction[before] and not (stop is not None and stop[first[after]]):
                last[before] = last[after]
                remove(after)
                count -= 1
        else:  # a leading run is absorbed by the following one
            first[after] = first[i]
            remove(i)
            count -= 1
            grown = after
        if length(grown) < min_length:
            heapq.heappush(heap, (length(grown), first[grown], grown))
    head = next(i for i in range(n) if alive[i]) if n else -1
    merged = []
    while head >= 0:
        merged.append((first[head], last[head], direction[head]))
        head = nxt[head]
    return merged


@dataclass(frozen=True, eq=False)
class Projection:
    """Nearest point of a query point on a segment path.

    ``index`` chord index (progress), ``frac`` position on it (in [0, 1] except on the extended
    end chords), ``s`` rear-axle arc length there [m], ``cross_track`` [m] (left of travel
    positive), ``theta`` and ``delta`` the reference heading and steering interpolated there [rad].
    """

    index: int
    frac: float
    s: float
    cross_track: float
    theta: float
    delta: float


@dataclass(frozen=True, eq=False)
class SegmentPath:
    """One gear segment of the reference (see module docstring). Arrays ``(n,)``, n >= 2."""

    direction: int  # +1 forward, -1 reverse
    knots: np.ndarray  # (n,) knot indices into the reference trajectory
    x: np.ndarray  # [m] rear axle
    y: np.ndarray
    theta: np.ndarray  # [rad] vehicle heading (not the direction of travel)
    delta: np.ndarray  # [rad] reference steering angle
    s: np.ndarray  # [m] rear-axle arc length from the segment start
    xf: np.ndarray  # [m] front axle (forward segments; equal to x, y for reverse ones)
    yf: np.ndarray

    @property
    def length(self) -> float:
        return float(self.s[-1])

    @property
    def end_pose(self) -> tuple[float, float, float]:
        return float(self.x[-1]), float(self.y[-1]), float(self.theta[-1])

    @classmethod
    def from_reference(cls, ref: Trajectory, first: int, last: int, direction: int, wheelbase: float) -> "SegmentPath":
        idx = np.arange(first, last + 1)
        x, y = ref.x[idx], ref.y[idx]
        keep = np.concatenate([[True], np.hypot(np.diff(x), np.diff(y)) > CHORD_EPS])
        if keep.sum() < 2:  # cannot happen for a gear segment (it moved), kept for safety
            keep[-1] = True
        idx = idx[keep]
        x, y, th = ref.x[idx], ref.y[idx], np.unwrap(ref.theta[idx])
        s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
        if direction > 0:
            xf, yf = x + wheelbase * np.cos(th), y + wheelbase * np.sin(th)
        else:
            xf, yf = x, y
        return cls(direction, idx, x, y, th, ref.delta[idx], s, xf, yf)

    def project(self, px: float, py: float, start: int, window: float, *, front: bool = False) -> Projection:
        """Nearest point of ``(px, py)`` on the rear-axle path (``front=False``) or on the
        front-axle path (``front=True``, forward segments) over the chords ``start ..`` whose
        start lies within ``window`` metres of arc length of chord ``start``."""
        xs, ys = (self.xf, self.yf) if front else (self.x, self.y)
        n_chords = len(xs) - 1
        start = min(max(start, 0), n_chords - 1)
        stop = int(np.searchsorted(self.s, self.s[start] + window, side="right"))
        stop = min(max(stop, start + 1), n_chords)
        ax, ay = xs[start:stop], ys[start:stop]
        bx, by = xs[start + 1 : stop + 1], ys[start + 1 : stop + 1]
        ex, ey = bx - ax, by - ay
        ll = np.maximum(ex * ex + ey * ey, 1e-18)  # front chords of a non-kinematic reference may vanish
        t = ((px - ax) * ex + (py - ay) * ey) / ll
        lo = np.zeros_like(t)
        hi = np.ones_like(t)
        if start == 0:
            lo[0] = -np.inf
        if stop == n_chords:
            hi[-1] = np.inf
        t = np.clip(t, lo, hi)
        qx, qy = ax + t * ex, ay + t * ey
        j = int(np.argmin((px - qx) ** 2 + (py - qy) ** 2))
        tj = float(t[j])
        k = start + j
        length = math.sqrt(ll[j])
        ux, uy = ex[j] / length, ey[j] / length  # knots run in the direction of travel, both gears
        cross = ux * (py - qy[j]) - uy * (px - qx[j])
        tc = min(max(tj, 0.0), 1.0)
        theta = float(self.theta[k] + tc * (self.theta[k + 1] - self.theta[k]))
        delta = float(self.delta[k] + tc * (self.delta[k + 1] - self.delta[k]))
        s = float(self.s[k] + tj * (self.s[k + 1] - self.s[k]))
        return Projection(k, tj, s, float(cross), theta, delta)
