"""One solver try of a segment-shaped NLP, shared by every OCP of the package: the segment OCP
(:mod:`parkmind.ocp.segment`), the joint two-gear re-solve (:mod:`parkmind.ocp.joint`) and the
signed-speed OCP (:mod:`parkmind.ocp.signed`).

:class:`TryStart` is what a try starts from (warm start, horizon bounds, the convex pieces per
knot); :func:`solve_try` pads the pieces into a cached NLP structure, sets the bounds, solves and
checks the iterate independently (:class:`SolvedTry`); :func:`from_iterate` is the re-solve rule
(add the pieces near the iterate); :func:`select_pieces` picks the pieces per knot near a path;
:func:`knot_trajectory` turns the knots into a :class:`~parkmind.trajectory.Trajectory`.
``options`` is a :class:`~parkmind.ocp.segment.SegmentOptions`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import Polygon

from parkmind.errors import SolverError
from parkmind.geometry.footprint import body_corners, footprint, footprint_corners
from parkmind.kinematics import model_for
from parkmind.ocp.collision import ConvexPiece, environment_pieces, hyperplane_warm_start, select_per_knot
from parkmind.ocp.evaluate import classify, evaluate_iterate
from parkmind.ocp.guess import PathGuess
from parkmind.ocp.result import TryRecord
from parkmind.ocp.transcription import build_nlp
from parkmind.trajectory import Trajectory

if TYPE_CHECKING:  # annotations only: segment.py imports this module
    from parkmind.ocp.segment import SegmentOptions

PIECE_BUCKETS = (1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64)  # padded pieces per knot
VERTEX_BUCKETS = (3, 4, 6, 8, 12, 16, 24, 32, 64)  # padded vertices per piece
DUMMY_OFFSET = 50.0  # [m] dummy pieces sit this far below the workspace


def bucket(n: int, buckets) -> int:
    for b in buckets:
        if n <= b:
            return b
    raise SolverError(f"{n} exceeds the largest supported size {buckets[-1]}; simplify the scene geometry")



def dummy_piece(scene) -> ConvexPiece:
    minx, miny, maxx, _ = scene.workspace.bounds
    c = np.array([0.5 * (minx + maxx), miny - DUMMY_OFFSET])
    verts = c + np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    return ConvexPiece(verts, "boundary", -1, (), Polygon(verts))


def select_pieces(scene, poses: np.ndarray, options: SegmentOptions) -> list[set]:
    """Pieces per knot 1..N near the footprints of ``poses`` ``(N + 1, 3)`` (see docs/ocp.md)."""
    corners = footprint_corners(scene.vehicle, poses)
    step = max(float(np.sum(np.hypot(*np.diff(poses[:, :2], axis=0).T))) / max(len(poses) - 1, 1), 1e-3)
    window = int(math.ceil(options.window_length / step))
    return [set(s) for s in select_per_knot(environment_pieces(scene), corners, options.piece_margin, window)[1:]]


@dataclass
class SolvedTry:
    record: TryRecord
    status: str
    sol: dict
    violations: list
    info: dict
    solver_status: str
    iterations: int
    solve_time: float
    cost: float
    outcome: str = "failed"  # the solver's own verdict: converged, max_iter, failed

    @property
    def score(self) -> tuple:
        return (self.status != "solved", sum(v.amount for v in self.violations))


@dataclass(frozen=True)
class TryStart:
    """What one try starts from."""

    cand: int  # index of the Dubins candidate
    X: np.ndarray  # (N + 1, nx) warm start
    U: np.ndarray  # (N, nu)
    T: float  # [s]
    T_bounds: tuple[float, float]  # [s]
    selection: list  # per knot 1..N, sets of piece indices
    extended: bool  # the "longer horizon" retry was used
    reason: str
    max_step: float  # [m] travel bound per interval for this try
    phases: tuple | None = None  # ((k, d, lo, hi), ...): the gear d up to knot k, at rest there in lo <= (x, y, theta) <= hi (ocp.joint)



def solve_try(scene, x_init, seg, cand: PathGuess, start: TryStart, theta_anchor: float, options, transcription, solver) -> SolvedTry:
    veh = scene.vehicle
    model = model_for(veh)
    pieces_all = environment_pieces(scene)
    X0, U0, N = start.X, start.U, len(start.U)
    sel = [sorted(s) for s in start.selection]
    used = sorted(set().union(*start.selection)) if sel else []
    P = bucket(max([len(s) for s in sel] + [1]), PIECE_BUCKETS)
    V = bucket(max([len(pieces_all[i].vertices) for i in used] + [3]), VERTEX_BUCKETS)
    t_build = time.perf_counter()
    try:
        nlp = build_nlp(N, P, V, transcription, solver, model)
    except RuntimeError as exc:
        raise SolverError(f"could not set up the NLP solver {solver.plugin!r}: {exc}") from None
    build_time = time.perf_counter() - t_build
    lay = nlp.layout
    dummy = dummy_piece(scene)
    slots = [[pieces_all[i] for i in s] + [dummy] * (P - len(s)) for s in sel]
    vertices = np.empty((N, P, V, 2))
    for t, row in enumerate(slots):
        for j, pc in enumerate(row):
            vv = pc.vertices
            vertices[t, j, : len(vv)] = vv
            vertices[t, j, len(vv) :] = vv.mean(axis=0)  # strictly interior: never an active row
    # -- margins: d_safe, or the start's own clearance to a piece it already is closer to
    start_fp = footprint(veh, x_init[:3])
    c0 = {i: max(float(shapely.distance(start_fp, pieces_all[i].polygon)), 0.0) for i in used}
    margins = np.array([[min(options.d_safe, c0[i]) for i in s] + [options.d_safe] * (P - len(s)) for s in sel])
    # -- warm start
    corners = footprint_corners(veh, X0[:, :3])
    phi0, b0, s0 = hyperplane_warm_start(corners[1:], slots, options.d_safe, prev_corners=corners[:-1])
    p = lay.join_p(
        model.parameters(veh), body_corners(veh), [seg.anchor.x, seg.anchor.y, theta_anchor], seg.w_pos, seg.w_theta,
        options.weights.vector(model), margins, vertices, phi0, b0,
    )
    # -- bounds
    inf = np.inf
    minx, miny, maxx, maxy = scene.workspace.bounds
    d = seg.direction  # +1 forward, -1 reverse; 0 (ocp.signed): v may take either sign
    x_lo, x_hi = model.state_bounds(veh)  # the car: v, delta; the robot: v, omega
    x_lo[:2], x_hi[:2] = (minx, miny), (maxx, maxy)
    x_lo[3], x_hi[3] = model.mode_speed_bounds(veh, d)
    Xlo, Xhi = np.tile(x_lo, (N + 1, 1)), np.tile(x_hi, (N + 1, 1))
    Xlo[0] = Xhi[0] = x_init
    Xlo[-1, 3] = Xhi[-1, 3] = 0.0
    if start.phases is not None:  # consecutive segments in one NLP, joined at stops (ocp.joint)
        first = 0
        for k, dd, lo, hi in start.phases:
            rows = slice(first + 1, k)
            Xlo[rows, 3], Xhi[rows, 3] = model.mode_speed_bounds(veh, dd)
            if k < N:  # a stop inside a terminal region; the last phase ends in the segment's own
                Xlo[k, :3], Xhi[k, :3] = lo, hi
                Xlo[k, 3] = Xhi[k, 3] = 0.0
            first = k
    if seg.radius == 0.0:
        Xlo[-1, :2] = Xhi[-1, :2] = [seg.anchor.x, seg.anchor.y]
    Xlo[-1, 2], Xhi[-1, 2] = theta_anchor - seg.heading_tol, theta_anchor + seg.heading_tol
    u_lo, u_hi = model.control_bounds(veh)
    Ulo, Uhi = np.tile(u_lo, (N, 1)), np.tile(u_hi, (N, 1))
    t_lo, t_hi = start.T_bounds
    zeros, infs = np.zeros((N, P)), np.full((N, P), inf)
    lbx = lay.join_w(Xlo, Ulo, t_lo, -infs, -infs, zeros)
    ubx = lay.join_w(Xhi, Uhi, t_hi, infs, infs, infs)
    w0 = np.clip(lay.join_w(X0, U0, start.T, phi0, b0, s0), lbx, ubx)
    n_sep = lay.n_g_sep
    steps = np.repeat(model.interval_steps(veh, start.max_step), N - 1)  # the car: travel; the robot: also the turn
    lbg = np.concatenate([np.zeros(lay.n_g_dyn), np.zeros(n_sep), -steps, [-inf]])
    ubg = np.concatenate([
        np.zeros(lay.n_g_dyn), np.full(n_sep, inf), steps,
        [inf if seg.radius == 0.0 else seg.radius**2],
    ])
    # -- solve
    t0 = time.perf_counter()
    out = nlp.solver(x0=w0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    solve_time = time.perf_counter() - t0
    stats = nlp.solver.stats()
    solver_status = str(stats.get("return_status", "unknown"))
    iterations = int(stats.get("iter_count", 0))
    sol = lay.split_w(np.asarray(out["x"]).ravel())
    real = np.array([[j < len(s) for j in range(P)] for s in sel], dtype=bool).reshape(N, P)
    sol["S"] = np.where(real, sol["S"], 0.0)
    cost = float(out["f"])
    violations, info = evaluate_iterate(
        scene, seg, sol, x_init, theta_anchor, replace(options, max_step=start.max_step),
        transcription.integrator, transcription.substeps,
    )
    outcome = solver.outcome(stats)
    status = classify(violations, outcome)
    record = TryRecord(
        guess_radius=cand.radius, guess_length=cand.length, guess_collision=cand.collision, N=N, pieces=len(used),
        status=status, solver_status=solver_status, iterations=iterations, solve_time=solve_time,
        build_time=build_time, cost=cost, reason=start.reason,
    )
    return SolvedTry(record, status, sol, violations, info, solver_status, iterations, solve_time, cost, outcome)


def from_iterate(scene, start: TryStart, att: SolvedTry, options) -> TryStart | None:
    """``start`` re-solved from ``att``'s iterate with the convex pieces near the iterate that its
    knots did not include yet, or None when there are none (the re-solve rule of every OCP here)."""
    near = select_pieces(scene, att.sol["X"][:, :3], options)
    merged = [a | b for a, b in zip(start.selection, near)]
    added = sum(len(m) - len(a) for m, a in zip(merged, start.selection))
    if not added:
        return None
    return replace(start, X=att.sol["X"], U=att.sol["U"], T=att.sol["T"], selection=merged,
                   reason=f"re-solve from the last iterate with {added} more knot/piece pairs")


def knot_trajectory(X, U, T, index: int, kinematics: str = "bicycle") -> Trajectory:
    """Knots ``X (N + 1, nx)``, controls ``U (N, nu)`` over ``T`` [s] as a trajectory of segment ``index``."""
    N = len(U)
    return Trajectory.from_arrays(np.linspace(0.0, T, N + 1), X, U, np.full(N + 1, index), kinematics)

