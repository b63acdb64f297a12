"""Vectorised Dubins paths (numpy), for screening many single-gear connections at once.

The segment OCP's guesses come from ``ompl.base.DubinsStateSpace`` (one path per Python call);
screening every connection out of a node that way costs milliseconds per node and dominates the
search. This module evaluates the six Dubins words (LSL, RSR, LSR, RSL, RLR, LRL; Shkel &
Lumelsky 2001, the formulas OMPL implements) for arrays of start/goal pairs, picks the shortest,
and samples ``K`` poses along each path. It is only a *screen*: the connection that the search
finally accepts is re-checked with OMPL's own path (:class:`~.reach.Connector`), and
``tests/decision/test_geometric_dubins.py`` checks that lengths agree with OMPL.

Conventions: poses ``(..., 3)`` = (x [m], y [m], theta [rad]); ``radius`` [m]; lengths in metres.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi
EPS = 1e-9
SNAP = 0.5e-6  # [rad] OMPL's DUBINS_EPS / 2: angles this close to 2 pi are 0
ZERO = -1e-7  # [-] OMPL's DUBINS_ZERO: squared lengths down to this count as 0 (rounding)
# word -> turning direction of its three segments (+1 left, -1 right, 0 straight)
WORDS = {
    "LSL": (1, 0, 1),
    "RSR": (-1, 0, -1),
    "LSR": (1, 0, -1),
    "RSL": (-1, 0, 1),
    "RLR": (-1, 1, -1),
    "LRL": (1, -1, 1),
}
_TURNS = np.array(list(WORDS.values()), dtype=float)  # (6, 3)


def _mod(x):
    """Angle in [0, 2 pi), with values within ``SNAP`` below 2 pi snapped to 0 (as OMPL's
    ``mod2pi``): an exact arc must not turn into a full loop by rounding."""
    m = np.mod(x, TWO_PI)
    if np.ndim(m) == 0:
        return np.where(TWO_PI - m < SNAP, 0.0, m)
    m[TWO_PI - m < SNAP] = 0.0  # in place: m is a fresh array
    return m


def _words(alpha, beta, d):
    """Normalised segment lengths (t, p, q) of the six words, ``(6, 3, N)``; NaN where a word does
    not exist."""
    sa, sb, ca, cb = np.sin(alpha), np.sin(beta), np.cos(alpha), np.cos(beta)
    cab = np.cos(alpha - beta)
    out = np.full((6, 3, len(d)), np.nan)
    with np.errstate(invalid="ignore"):
        # LSL
        p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb)
        tmp = np.arctan2(cb - ca, d + sa - sb)
        ok = p2 >= ZERO
        out[0] = np.where(ok, [_mod(-alpha + tmp), np.sqrt(np.maximum(p2, 0.0)), _mod(beta - tmp)], np.nan)
        # RSR
        p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa)
        tmp = np.arctan2(ca - cb, d - sa + sb)
        ok = p2 >= ZERO
        out[1] = np.where(ok, [_mod(alpha - tmp), np.sqrt(np.maximum(p2, 0.0)), _mod(-beta + tmp)], np.nan)
        # LSR
        p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb)
        p = np.sqrt(np.maximum(p2, 0.0))
        tmp = np.arctan2(-ca - cb, d + sa + sb) - np.arctan2(-2.0, p)
        ok = p2 >= ZERO
        out[2] = np.where(ok, [_mod(-alpha + tmp), p, _mod(-beta + tmp)], np.nan)
        # RSL
        p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb)
        p = np.sqrt(np.maximum(p2, 0.0))
        tmp = np.arctan2(ca + cb, d - sa - sb) - np.arctan2(2.0, p)
        ok = p2 >= ZERO
        out[3] = np.where(ok, [_mod(alpha - tmp), p, _mod(beta - tmp)], np.nan)
        # RLR
        c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0
        ok = np.abs(c) <= 1.0
        p = _mod(TWO_PI - np.arccos(np.minimum(np.maximum(c, -1.0), 1.0)))  # = np.clip, without its overhead
        t = _mod(alpha - np.arctan2(ca - cb, d - sa + sb) + 0.5 * p)
        out[4] = np.where(ok, [t, p, _mod(alpha - beta - t + p)], np.nan)
        # LRL
        c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0
        ok = np.abs(c) <= 1.0
        p = _mod(TWO_PI - np.arccos(np.minimum(np.maximum(c, -1.0), 1.0)))
        t = _mod(-alpha - np.arctan2(ca - cb, d + sa - sb) + 0.5 * p)
        out[5] = np.where(ok, [t, p, _mod(beta - alpha - t + p)], np.nan)
    return out


def shortest(a: np.ndarray, b: np.ndarray, radius: float):
    """Shortest Dubins paths from poses ``a`` to ``b`` (``(N, 3)`` each, broadcastable).

    Returns ``(length [m] (N,), turns (N, 3), segment lengths [m] (N, 3))``."""
    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.atleast_2d(np.asarray(b, dtype=float))
    a, b = np.broadcast_arrays(a, b)
    dx, dy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    d = np.hypot(dx, dy) / radius
    th = np.where(d > EPS, np.arctan2(dy, dx), 0.0)
    alpha, beta = _mod(a[:, 2] - th), _mod(b[:, 2] - th)
    w = _words(alpha, beta, d)  # (6, 3, N)
    total = np.nansum(w, axis=1)
    total = np.where(np.any(np.isnan(w), axis=1), np.inf, total)  # (6, N)
    k = np.argmin(total, axis=0)
    n = np.arange(len(d))
    seg = w[k, :, n] * radius  # (N, 3)
    return total[k, n] * radius, _TURNS[k], seg


def sample(a: np.ndarray, turns: np.ndarray, seg: np.ndarray, radius: float, fractions: np.ndarray) -> np.ndarray:
    """Poses ``(N, K, 3)`` at ``fractions`` (K,) of each path's length (paths from :func:`shortest`)."""
    a = np.atleast_2d(np.asarray(a, dtype=float))
    n = len(seg)
    a = np.broadcast_to(a, (n, 3))
    total = seg.sum(axis=1)  # (N,)
    s = total[:, None] * np.asarray(fractions, dtype=float)[None, :]  # (N, K) distance along
    # pose at the start of each segment
    starts = np.empty((n, 3, 3))
    starts[:, 0] = a
    for i in range(2):
        starts[:, i + 1] = _advance(starts[:, i], turns[:, i], seg[:, i], radius)
    ends = np.cumsum(seg, axis=1)  # (N, 3)
    idx = np.minimum((s[:, :, None] > ends[:, None, :]).sum(axis=2), 2)  # segment index per sample
    offset = s - np.take_along_axis(np.concatenate([np.zeros((n, 1)), ends[:, :2]], axis=1), idx, axis=1)
    p0 = np.take_along_axis(starts, idx[:, :, None], axis=1)  # (N, K, 3)
    tk = np.take_along_axis(turns, idx, axis=1)  # (N, K)
    return _advance(p0.reshape(-1, 3), tk.ravel(), offset.ravel(), radius).reshape(n, -1, 3)


def _advance(p: np.ndarray, turn: np.ndarray, length: np.ndarray, radius: float) -> np.ndarray:
    """Poses after driving ``length`` [m] forward with turn -1/0/+1 at ``radius`` from ``p``."""
    x, y, th = p[:, 0], p[:, 1], p[:, 2]
    phi = turn * length / radius
    straight = turn == 0
    th1 = th + phi
    with np.errstate(invalid="ignore", divide="ignore"):
        xs = np.where(straight, x + length * np.cos(th), x + radius * turn * (np.sin(th1) - np.sin(th)))
        ys = np.where(straight, y + length * np.sin(th), y - radius * turn * (np.cos(th1) - np.cos(th)))
    out = np.empty((len(xs), 3))
    out[:, 0], out[:, 1], out[:, 2] = xs, ys, th1
    return out
