"""Constant-steering path pieces: the motion primitives, the Reeds–Shepp segments and their poses.

A :class:`Piece` is an arc (or straight) of the rear-axle bicycle at constant steering ``steer``
driven ``length`` metres in gear ``direction`` (+1 forward, -1 reverse). Its curvature is
``kappa = tan(steer) / wheelbase`` [1/m] (positive turns left when driving forward); after a signed
travel ``sigma = direction * s`` the pose is, exactly,

    theta = theta0 + kappa sigma,   x = x0 + (sin theta - sin theta0) / kappa,
    y = y0 - (cos theta - cos theta0) / kappa        (x0 + sigma cos theta0, ... for kappa = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from parkmind.search.reeds_shepp import RSPath


@dataclass(frozen=True, slots=True)
class Piece:
    """``length`` [m] > 0 at steering ``steer`` [rad] in gear ``direction`` (+1 / -1)."""

    direction: int
    steer: float  # [rad]
    length: float  # [m]
    curvature: float  # [1/m] tan(steer) / wheelbase


def make_piece(direction: int, steer: float, length: float, wheelbase: float) -> Piece:
    return Piece(int(direction), float(steer), float(length), math.tan(steer) / wheelbase)


def advance(poses: np.ndarray, sigma, kappa) -> np.ndarray:
    """Poses ``(..., 3)`` after signed travel ``sigma`` [m] at curvature ``kappa`` [1/m]
    (broadcasting over all three). Branch-free form of the module formula, exact for straight
    pieces too: with ``u = kappa sigma``, ``S = sin(u) / u``, ``C = (1 - cos u) / u``,
    ``dx = sigma (cos theta0 S - sin theta0 C)``, ``dy = sigma (sin theta0 S + cos theta0 C)``."""
    p = np.asarray(poses, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    u = np.asarray(kappa, dtype=float) * sigma
    zero = u == 0.0
    u_safe = np.where(zero, 1.0, u)
    sinc = np.where(zero, 1.0, np.sin(u) / u_safe)  # sin(u) / u
    cosc = 2.0 * np.sin(0.5 * u) ** 2 / u_safe  # (1 - cos u) / u, no cancellation; 0 at u = 0
    c0, s0 = np.cos(p[..., 2]), np.sin(p[..., 2])
    shape = np.broadcast_shapes(p.shape[:-1], sigma.shape, u.shape)
    out = np.empty(shape + (3,))
    out[..., 0] = p[..., 0] + sigma * (c0 * sinc - s0 * cosc)
    out[..., 1] = p[..., 1] + sigma * (s0 * sinc + c0 * cosc)
    out[..., 2] = p[..., 2] + u
    return out


def compose(base: np.ndarray, rel: np.ndarray) -> np.ndarray:
    """World poses of body-frame offsets: ``base (3,)`` composed with ``rel (..., 3)``."""
    c, s = math.cos(base[2]), math.sin(base[2])
    out = np.empty(np.shape(rel))
    out[..., 0] = base[0] + c * rel[..., 0] - s * rel[..., 1]
    out[..., 1] = base[1] + s * rel[..., 0] + c * rel[..., 1]
    out[..., 2] = base[2] + rel[..., 2]
    return out


def sample_counts(lengths, step: float) -> np.ndarray:
    """Number of equal sub-steps of at most ``step`` [m] per piece length."""
    return np.maximum(1, np.ceil(np.asarray(lengths, dtype=float) / step - 1e-9)).astype(int)


@dataclass(frozen=True, eq=False)
class SampledPath:
    """Poses along consecutive pieces: knot 0 is the start, then ``counts[i]`` equal steps per
    piece (so piece boundaries are knots). ``piece[k]`` is the piece driven from knot k to k+1
    (the last knot repeats the last piece); ``step[k]`` the reference-point travel [m] of that step."""

    poses: np.ndarray  # (K, 3)
    piece: np.ndarray  # (K,) int
    step: np.ndarray  # (K,) [m]
    counts: np.ndarray  # (n_pieces,)


def sample_pieces(start: Sequence[float], pieces: Sequence[Piece], step: float) -> SampledPath:
    """Sample ``pieces`` driven one after the other from ``start`` every <= ``step`` metres."""
    start = np.asarray(start, dtype=float)
    if not pieces:
        return SampledPath(start[None, :], np.zeros(1, int), np.zeros(1), np.zeros(0, int))
    lengths = np.array([p.length for p in pieces])
    sigma = lengths * np.array([p.direction for p in pieces])
    kappa = np.array([p.curvature for p in pieces])
    counts = sample_counts(lengths, step)
    # start pose of every piece (sequential, few pieces), then all samples at once
    starts = np.empty((len(pieces), 3))
    here = start
    for i in range(len(pieces)):
        starts[i] = here
        here = advance(here, sigma[i], kappa[i])
    piece = np.repeat(np.arange(len(pieces)), counts)
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    frac = (np.arange(len(piece)) - np.repeat(first, counts) + 1) / counts[piece]
    poses = advance(starts[piece], sigma[piece] * frac, kappa[piece])
    steps = (lengths / counts)[piece]
    return SampledPath(np.concatenate([start[None, :], poses]), np.concatenate([piece, [len(pieces) - 1]]),
                       np.concatenate([steps, steps[-1:]]), counts)


def rs_pieces(path: RSPath, max_steer: float, wheelbase: float) -> list[Piece]:
    """The pieces of a Reeds–Shepp path (turns at ``+-max_steer``)."""
    out = []
    for seg in path.segments:
        steer = seg.curvature_sign * max_steer
        out.append(make_piece(1 if seg.length > 0 else -1, steer, abs(seg.length), wheelbase))
    return out


def merge_pieces(pieces: Sequence[Piece]) -> list[Piece]:
    """Join consecutive pieces of equal gear and steering; drop empty ones."""
    out: list[Piece] = []
    for p in pieces:
        if p.length <= 0.0:
            continue
        if out and out[-1].direction == p.direction and out[-1].steer == p.steer:
            q = out[-1]
            out[-1] = Piece(q.direction, q.steer, q.length + p.length, q.curvature)
        else:
            out.append(p)
    return out
