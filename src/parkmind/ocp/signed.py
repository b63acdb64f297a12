"""The signed-speed OCP: one optimal-control problem over a whole task whose speed may change sign.

The Table I baselines "Direct OCP" and "HA* + OCP" optimise a reference over the whole task, with
the direction of travel left to the solver (``v in [-v_max, v_max]``), instead of one OCP per
single-gear segment. :func:`solve_signed` uses the segment OCP's machinery unchanged: the cached
multiple-shooting NLP (:mod:`parkmind.ocp.transcription`), the shared-hyperplane-per-interval
collision rows with per-knot convex pieces (:mod:`parkmind.ocp.collision`), the travel bound
``|v_t| dt <= max_step``, the bounds, ``d_safe``, the cost and the independent checks
(:mod:`parkmind.ocp.evaluate`). Only three things differ from :func:`parkmind.ocp.solve_segment`:

* the target is the task goal as an exact terminal pose (like a final segment) with ``v_T = 0``,
  and the speed bounds are ``[-v_max, v_max]`` at every knot (a segment with ``direction == 0``);
* the initial guess is given by the caller (a dense path, a state array or a trajectory) instead
  of a single-gear Dubins path, and ``N`` is chosen from its length with larger buckets
  (:data:`SIGNED_N_BUCKETS`, up to 300 intervals);
* the solution is cut into gears afterwards (:func:`split_gears`): where ``v`` changes sign
  between two knots, a knot is inserted at the exact zero crossing of the (piecewise linear) speed,
  so every interval has one direction and the common validator can check each gear with
  :func:`gear_grounded` (one zero-size terminal region per cusp, the goal at the end).

Budgets: the deadline machinery lives in :mod:`parkmind.deadline` (the active deadline) and
:mod:`parkmind.ocp.budgeted` (:class:`BudgetedIpopt`, :class:`DeadlineGuard`); the names are
re-exported here for existing callers. See ``docs/planners.md``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from parkmind.deadline import DEADLINE_GRACE, deadline_remaining, solver_deadline
from parkmind.kinematics import require
from parkmind.ocp.budgeted import DIED_STATUS, KILLED_STATUS, BudgetedIpopt, DeadlineGuard
from parkmind.ocp.evaluate import make_diagnostics
from parkmind.ocp.grounding import GOAL_HEADING_TOL, GOAL_RADIUS
from parkmind.ocp.guess import T_MIN, KnotGuess, PathGuess, path_collision, speed_profile
from parkmind.ocp.model import BICYCLE, step
from parkmind.ocp.nlp_try import TryStart, from_iterate, select_pieces, solve_try
from parkmind.ocp.result import SegmentDiagnostics, TryRecord, finite_or_none
from parkmind.ocp.segment import STEP_SLACK, SegmentOptions
from parkmind.ocp.solvers import Ipopt
from parkmind.ocp.transcription import MultipleShooting
from parkmind.plan.types import GroundedSegment
from parkmind.scene.pose import Pose, wrap_angle
from parkmind.trajectory import Trajectory

SIGNED_N_BUCKETS = (40, 50, 60, 80, 100, 120, 150, 180, 210, 240, 270, 300)  # interval counts (NLP structures)
CUSP_SPEED_TOL = 1.0e-3  # [m/s] |v| at or below this is "stopped" (= the validator's mode_speed_tol)
SPLIT_SUBSTEP = 0.005  # [s] RK4 substep when integrating a knot interval up to a zero crossing
DENSE_SPACING = 0.05  # [m] arc length between samples of a pose guess after resampling

__all__ = [  # the deadline names re-exported for callers of the first budgeted IPOPT
    "DEADLINE_GRACE", "DIED_STATUS", "KILLED_STATUS", "BudgetedIpopt", "DeadlineGuard", "deadline_remaining",
    "solver_deadline", "SignedOptions", "SignedResult", "solve_signed", "split_gears", "gear_grounded",
]


# -- options and result ---------------------------------------------------------------------------
@dataclass(frozen=True)
class SignedOptions:
    """Settings of :func:`solve_signed`. ``base`` carries everything shared with the segment OCP
    (``d_safe``, cost weights, piece selection, step bound, time bounds, check tolerances)."""

    base: SegmentOptions = field(default_factory=SegmentOptions)
    n_min: int = 40  # intervals, lower clamp
    n_max: int = 300  # intervals, upper clamp (the step bound is relaxed beyond it, see docs)
    max_tries: int = 2  # solver calls: the first, and a re-solve with pieces the iterate came near (only with
    # at least the first try's wall time left before the solver deadline)
    cusp_speed_tol: float = CUSP_SPEED_TOL  # [m/s]

    def __post_init__(self) -> None:
        if not 2 <= self.n_min <= self.n_max:
            raise ValueError(f"need 2 <= n_min <= n_max, got {self.n_min}, {self.n_max}")
        if self.max_tries < 1:
            raise ValueError(f"max_tries must be >= 1, got {self.max_tries}")


@dataclass(frozen=True)
class SignedTarget:
    """The task goal seen as a segment with free direction (``direction == 0``): what the segment
    OCP's internals need (same attributes as :class:`~parkmind.plan.types.GroundedSegment`)."""

    anchor: Pose
    w_pos: float = 1000.0  # paper's goal weights (eq. 6)
    w_theta: float = 2000.0
    index: int = 0
    mode: str = "signed"
    rationale: str = "whole task, signed speed"
    rho: float | None = None
    radius: float = GOAL_RADIUS  # [m] the goal region of ocp.grounding (same for every OCP planner)
    heading_tol: float = GOAL_HEADING_TOL  # [rad]
    is_final: bool = True
    direction: int = 0


@dataclass(frozen=True, eq=False)
class SignedResult:
    """Outcome of :func:`solve_signed` (non-convergence is a status, never an exception).

    ``trajectory`` is the solution cut into gears (``segment`` = gear index, cusp knots
    inserted, see :func:`split_gears`), ``grounded`` its per-gear segments for the validator,
    ``knots`` the raw OCP knots (``segment`` all 0), ``guess`` the knot guess the solver started
    from. ``status`` as for segments (:data:`parkmind.ocp.result.STATUSES`)."""

    success: bool
    status: str
    solver_status: str
    iterations: int
    solve_time: float  # [s] summed over tries, solver calls only
    build_time: float  # [s] NLP construction (0 when cached)
    cost: float
    N: int
    trajectory: Trajectory
    grounded: tuple[GroundedSegment, ...]
    knots: Trajectory
    guess: Trajectory
    diagnostics: SegmentDiagnostics

    @property
    def gear_changes(self) -> int:
        return len(self.grounded) - 1

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        """JSON-ready dict (world frame with ``origin``), shaped like a segment result."""
        return {
            "segment": 0,
            "kind": "signed",
            "success": self.success,
            "status": self.status,
            "solver_status": self.solver_status,
            "iterations": self.iterations,
            "solve_time": finite_or_none(self.solve_time),
            "build_time": finite_or_none(self.build_time),
            "cost": finite_or_none(self.cost),
            "N": self.N,
            "gears": len(self.grounded),
            "trajectory": self.trajectory.to_dict(origin),
            "diagnostics": self.diagnostics.to_dict(origin),
        }


# -- initial guess --------------------------------------------------------------------------------
def _directions_from_poses(poses: np.ndarray) -> np.ndarray:
    """Direction of the motion leaving each sample: +1 if the displacement points along the
    heading, -1 against it (the last sample repeats)."""
    d = np.diff(poses[:, :2], axis=0)
    along = d[:, 0] * np.cos(poses[:-1, 2]) + d[:, 1] * np.sin(poses[:-1, 2])
    out = np.where(along < 0.0, -1, 1)
    return np.append(out, out[-1]) if len(out) else np.ones(1, dtype=int)


def _steering_from_path(s: np.ndarray, theta: np.ndarray, direction: np.ndarray, vehicle) -> np.ndarray:
    """``tan(delta) = L dtheta/dsigma`` with ``sigma`` the signed travelled distance, clipped."""
    if len(s) < 3 or s[-1] <= 1e-9:
        return np.zeros(len(s))
    dsig = np.diff(s) * direction[:-1]
    dth = np.diff(theta)
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = np.where(np.abs(dsig) > 1e-9, dth / dsig, 0.0)
    k = np.concatenate([[kappa[0]], 0.5 * (kappa[:-1] + kappa[1:]), [kappa[-1]]])
    return np.clip(np.arctan(vehicle.wheelbase * k), -vehicle.max_steer, vehicle.max_steer)


def _dense_from_poses(poses: np.ndarray, directions) -> dict:
    """Resample a pose path at :data:`DENSE_SPACING` (headings unwrapped; directions kept)."""
    poses = np.asarray(poses, dtype=float).copy()
    poses[:, 2] = np.unwrap(poses[:, 2])
    d = _directions_from_poses(poses) if directions is None else np.asarray(directions, dtype=int).ravel()
    if d.shape != (len(poses),) or not np.all(np.isin(d, (-1, 1))):
        raise ValueError(f"directions must be {len(poses)} values of +1 / -1")
    ds = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    keep = np.concatenate([[True], ds > 1e-9])
    poses, d = poses[keep], d[keep]
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
    if s[-1] <= 1e-9:
        return {"s": s, "poses": poses, "direction": d}
    grid = np.unique(np.concatenate([np.linspace(0.0, s[-1], int(math.ceil(s[-1] / DENSE_SPACING)) + 1), s]))
    idx = np.clip(np.searchsorted(s, grid, side="right") - 1, 0, len(s) - 1)
    dense = np.column_stack([np.interp(grid, s, poses[:, i]) for i in range(3)])
    return {"s": grid, "poses": dense, "direction": d[idx]}


def knot_guess_from_path(poses, directions, N: int, x_init, vehicle, v_nominal: float, accel: float) -> KnotGuess:
    """Knot guess along a pose path ``(K, 3)`` driven in ``directions`` (+1 / -1 per sample; None:
    from the displacement against the heading): a trapezoidal speed profile per gear run (rest at
    every cusp and at the end), knots uniform in time, ``delta`` from the path curvature, controls
    as clipped finite differences. Knot 0 is exactly ``x_init``."""
    dense = _dense_from_poses(poses, directions)
    s, P, d = dense["s"], dense["poses"], dense["direction"]
    P[:, 2] += 2.0 * math.pi * round((float(x_init[2]) - P[0, 2]) / (2.0 * math.pi))
    delta = _steering_from_path(s, P[:, 2], d, vehicle)
    # gear runs: maximal stretches of constant direction (of the motion leaving each sample)
    change = np.flatnonzero(np.diff(d[:-1]) != 0) + 1 if len(d) > 2 else np.zeros(0, dtype=int)
    bounds = [0, *change.tolist(), len(s) - 1]
    t_parts, s_parts, v_parts = [np.zeros(1)], [np.zeros(1)], [np.zeros(1)]
    t_end = 0.0
    for a, b in zip(bounds[:-1], bounds[1:]):
        length = float(s[b] - s[a])
        if length <= 1e-9:
            continue
        sp, vp, tp = speed_profile(length, 0.0, min(v_nominal, vehicle.max_speed), accel)
        t_parts.append(t_end + tp[1:])
        s_parts.append(s[a] + sp[1:])
        v_parts.append(d[a] * vp[1:])
        t_end += float(tp[-1])
    tt, ss, vv = np.concatenate(t_parts), np.concatenate(s_parts), np.concatenate(v_parts)
    T = max(t_end, T_MIN)
    stretch = T / t_end if t_end > 0 else 1.0
    tk = np.linspace(0.0, T, N + 1)
    sk = np.interp(tk, tt * stretch, ss)
    vk = np.interp(tk, tt * stretch, vv) / stretch
    vk[-1] = 0.0
    X = np.column_stack([np.interp(sk, s, P[:, i]) for i in range(3)] + [vk, np.interp(sk, s, delta)])
    X[0] = x_init
    return KnotGuess(X, _controls(X, T / N, vehicle), T)


def knot_guess_from_trajectory(traj: Trajectory, N: int, x_init, vehicle) -> KnotGuess:
    """Resample a trajectory's states onto ``N + 1`` knots uniform in its own time; controls are
    its controls averaged over each new interval (= finite differences of the resampled ``v`` and
    ``delta``), clipped to the limits. Knot 0 is exactly ``x_init``."""
    t = traj.t - traj.t[0]
    T = max(float(t[-1]), T_MIN)
    theta = np.unwrap(traj.theta)
    theta += 2.0 * math.pi * round((float(x_init[2]) - theta[0]) / (2.0 * math.pi))
    tk = np.linspace(0.0, float(t[-1]), N + 1)
    X = np.column_stack([np.interp(tk, t, col) for col in (traj.x, traj.y, theta, traj.v, traj.delta)])
    X[0] = x_init
    X[-1, 3] = 0.0
    return KnotGuess(X, _controls(X, T / N, vehicle), T)


def _controls(X: np.ndarray, dt: float, vehicle) -> np.ndarray:
    return np.column_stack([
        np.clip(np.diff(X[:, 3]) / dt, -vehicle.max_accel, vehicle.max_accel),
        np.clip(np.diff(X[:, 4]) / dt, -vehicle.max_steer_rate, vehicle.max_steer_rate),
    ])


def choose_signed_n(length: float, step_length: float, options: SignedOptions) -> int:
    """Intervals for a guess of ``length`` [m]: ``ceil(length / step_length)`` clamped to
    ``[n_min, n_max]`` and rounded up to the next of :data:`SIGNED_N_BUCKETS` within the cap."""
    n = int(min(options.n_max, max(options.n_min, math.ceil(length / step_length))))
    up = next((b for b in SIGNED_N_BUCKETS if b >= n), n)
    return up if up <= options.n_max else n


# -- gears ----------------------------------------------------------------------------------------
def _integrate(x, u, duration: float, wheelbase: float) -> np.ndarray:
    n = max(1, int(math.ceil(duration / SPLIT_SUBSTEP)))
    return step(np.asarray(x, dtype=float), u, duration, wheelbase, integrator="rk4", substeps=n)


def split_gears(knots: Trajectory, wheelbase: float, tol: float = CUSP_SPEED_TOL) -> Trajectory:
    """Cut a signed-speed trajectory into gears; ``segment`` becomes the gear index.

    Knot directions are ``sign(v)`` where ``|v| > tol``, else 0. Between two consecutive moving
    knots of opposite direction: if they are neighbours, ``v`` (linear on the interval, constant
    ``a``) crosses zero inside it, so a knot is inserted at ``t* = t_k - v_k / a_k`` (the state
    integrated with RK4, :data:`SPLIT_SUBSTEP`; ``v = 0`` exactly) carrying the same controls;
    otherwise the stopped knot with the smallest ``|v|`` between them is the cusp. The cusp knot
    starts the next gear (shared knot, as in :class:`~parkmind.trajectory.Trajectory`)."""
    tr = knots
    X = np.column_stack([tr.x, tr.y, tr.theta, tr.v, tr.delta])
    U = np.column_stack([tr.a, tr.steer_rate])
    v = X[:, 3]
    d = np.where(np.abs(v) > tol, np.sign(v), 0.0)
    moving = np.flatnonzero(d != 0)
    cusp_at: dict[int, float | None] = {}  # knot index -> None (that knot) or insertion time
    for i, j in zip(moving[:-1], moving[1:]):
        if d[i] == d[j]:
            continue
        if j == i + 1:
            a = U[i, 0]
            frac = -v[i] / a if a != 0.0 else 0.5 * (tr.t[j] - tr.t[i])
            cusp_at[int(i)] = float(min(max(frac, 0.0), tr.t[j] - tr.t[i]))
        else:
            c = int(i + 1 + np.argmin(np.abs(v[i + 1 : j])))
            cusp_at[c] = None
    rows_t, rows_x, rows_u, labels = [], [], [], []
    gear = 0
    for k in range(len(tr)):
        if cusp_at.get(k, 0.0) is None:
            gear += 1
        rows_t.append(tr.t[k])
        rows_x.append(X[k])
        rows_u.append(U[k])
        labels.append(gear)
        tau = cusp_at.get(k)
        if tau is not None and k + 1 < len(tr):
            xs = _integrate(X[k], U[k], tau, wheelbase)
            xs[3] = 0.0
            gear += 1
            rows_t.append(tr.t[k] + tau)
            rows_x.append(xs)
            rows_u.append(U[k])
            labels.append(gear)
    Xs, Us = np.array(rows_x), np.array(rows_u)
    Us[-1] = Us[-2] if len(Us) > 1 else Us[-1]
    return Trajectory(t=np.array(rows_t), x=Xs[:, 0], y=Xs[:, 1], theta=Xs[:, 2], v=Xs[:, 3], delta=Xs[:, 4],
                      a=Us[:, 0], steer_rate=Us[:, 1], segment=np.array(labels))


def gear_grounded(scene, trajectory: Trajectory, rationale: str = "signed OCP gear") -> tuple[GroundedSegment, ...]:
    """One :class:`GroundedSegment` per gear of a :func:`split_gears` trajectory, for the
    validator: the mode is the sign of the gear's mean speed, intermediate gears end at their cusp
    knot with a zero-size terminal region, the last one at the goal. Weights and ``rho`` carry no
    meaning here (0 / None)."""
    seg = trajectory.segment
    n = int(seg.max()) + 1 if len(seg) else 1
    change = np.flatnonzero(np.diff(seg) != 0) + 1
    out = []
    for i in range(n):
        ks = np.flatnonzero(seg == i)
        ks = np.append(ks, ks[-1] + 1) if ks[-1] + 1 < len(seg) else ks  # the interval into the cusp
        mode = "forward" if float(np.sum(trajectory.v[ks])) >= 0.0 else "reverse"
        if i < n - 1:
            k = int(change[i])
            anchor = Pose(float(trajectory.x[k]), float(trajectory.y[k]), float(trajectory.theta[k]))
            out.append(GroundedSegment(i, anchor, mode, rationale, None, 0.0, 0.0, 0.0, 0.0, False))
        else:
            out.append(GroundedSegment(i, scene.goal, mode, rationale, None, 0.0, 0.0, 0.0, 0.0, True))
    return tuple(out)


# -- the solve ------------------------------------------------------------------------------------
def _as_knot_trajectory(X, U, T) -> Trajectory:
    N = len(U)
    return Trajectory(t=np.linspace(0.0, T, N + 1), x=X[:, 0], y=X[:, 1], theta=X[:, 2], v=X[:, 3], delta=X[:, 4],
                      a=np.append(U[:, 0], U[-1, 0]), steer_rate=np.append(U[:, 1], U[-1, 1]),
                      segment=np.zeros(N + 1, dtype=int))


def _guess_length(guess) -> float:
    if isinstance(guess, Trajectory):
        return float(np.sum(np.hypot(np.diff(guess.x), np.diff(guess.y))))
    g = np.asarray(guess, dtype=float)
    return float(np.sum(np.hypot(*np.diff(g[:, :2], axis=0).T)))


def solve_signed(
    scene,
    x_init,
    goal: Pose | None,
    guess,
    options: SignedOptions = SignedOptions(),
    *,
    directions=None,
    transcription: MultipleShooting = MultipleShooting(),
    solver=Ipopt(),
    label: str = "guess",
    min_length: float = 0.0,
) -> SignedResult:
    """Solve the signed-speed OCP from ``x_init = [x, y, theta, v, delta]`` to ``goal`` (default
    ``scene.goal``; exact terminal pose, at rest), starting from ``guess``:

    * a :class:`~parkmind.trajectory.Trajectory` (e.g. Hybrid A*'s): its states resampled in its
      own time (:func:`knot_guess_from_trajectory`);
    * an array ``(K, 5)`` of states along a path (``v`` gives the direction of each sample) or
      ``(K, 3)`` poses with optional ``directions`` (default: displacement against heading):
      re-timed with a speed profile per gear (:func:`knot_guess_from_path`).

    ``N`` follows from the guess length, or from ``min_length`` [m] if that is longer (a known lower
    bound of the path length, e.g. the Reeds–Shepp distance: with the travel bound ``|v| dt <=
    max_step`` a guess much shorter than any feasible path would cap the reachable path length at
    ``N max_step``; the horizon bound ``T_hi`` grows with it as well); ``transcription.N``
    overrides. ``label`` names the guess in the diagnostics. Raises only for bad input
    (``ValueError``) or an unusable back end / vehicle (:class:`~parkmind.errors.SolverError`)."""
    veh = scene.vehicle
    require(veh, "the signed-speed OCP (Direct OCP, HA*+OCP, SMC-OCP)", supported=("bicycle",))
    x = np.asarray(x_init, dtype=float).ravel()
    if x.shape != (BICYCLE.nx,) or not np.all(np.isfinite(x)):
        raise ValueError(f"x_init must be 5 finite numbers [x, y, theta, v, delta], got {x_init!r}")
    goal = scene.goal if goal is None else goal
    base = options.base.resolved(veh)
    if not isinstance(guess, Trajectory):
        arr = np.asarray(guess, dtype=float)
        if arr.ndim != 2 or arr.shape[1] not in (3, 5) or len(arr) < 2 or not np.all(np.isfinite(arr)):
            raise ValueError(f"guess must be a Trajectory or a finite (K, 3) / (K, 5) array with K >= 2, got shape {arr.shape}")
        if arr.shape[1] == 5 and directions is None:
            v = arr[:, 3]
            sign = np.where(v < 0.0, -1, 1)
            directions = np.where(np.abs(v) > 0.0, sign, _directions_from_poses(arr[:, :3]))
        guess = arr[:, :3]
    length = max(_guess_length(guess), 1e-3)
    capacity = max(length, float(min_length))
    N = transcription.N or choose_signed_n(capacity, base.step_length, options)
    if isinstance(guess, Trajectory):
        k = knot_guess_from_trajectory(guess, N, x, veh)
    else:
        k = knot_guess_from_path(guess, directions, N, x, veh, base.v_nominal, base.accel_fraction * veh.max_accel)
    theta_goal = float(k.X[-1, 2]) + float(wrap_angle(goal.theta - k.X[-1, 2]))
    target = SignedTarget(Pose(goal.x, goal.y, goal.theta))
    s_knots = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(k.X[:, :2], axis=0).T))])
    cand = PathGuess(math.nan, 0, s_knots, k.X[:, :3], k.X[:, 4], path_collision(scene, k.X[:, :3]), kind="given")
    t_lo = max(base.time_bounds[0] * k.T, base.min_dt * N)
    t_hi = max(base.time_bounds[1] * max(k.T, float(min_length) / base.v_nominal), t_lo + 1.0)
    max_step = max(base.max_step, STEP_SLACK * capacity / N)
    start = TryStart(0, k.X, k.U, k.T, (t_lo, t_hi), select_pieces(scene, k.X[:, :3], base), False,
                   f"{label}, {length:.1f} m, N={N}", max_step)
    tries = []
    needed = 0.0  # [s] a re-solve starts only with at least the first try's wall time left
    while start is not None and len(tries) < options.max_tries and deadline_remaining() > needed:
        t_try = time.perf_counter()
        att = solve_try(scene, x, target, cand, start, theta_goal, base, transcription, solver)
        tries.append(att)
        needed = max(needed, time.perf_counter() - t_try)
        if att.status != "collision":  # solved, or a failure a re-solve from the iterate cannot fix
            break
        start = from_iterate(scene, start, att, base)
    guess_traj = _as_knot_trajectory(k.X, k.U, k.T)
    if not tries:  # the deadline had already passed
        diag = SegmentDiagnostics(None, (), False, math.nan, math.nan, 0.0, 0.0, math.nan, -1, "", math.nan, (),
                                  (), "signed OCP not started: the time budget was already used up")
        return SignedResult(False, "max_iter", "not_solved", 0, 0.0, 0.0, math.nan, N, guess_traj,
                            gear_grounded(scene, guess_traj), guess_traj, guess_traj, diag)
    best = next((a for a in tries if a.status == "solved"), None) or min(tries, key=lambda a: a.score)
    knots = _as_knot_trajectory(best.sol["X"], best.sol["U"], best.sol["T"])
    traj = split_gears(knots, veh.wheelbase, options.cusp_speed_tol)
    records: list[TryRecord] = [a.record for a in tries]
    note = "" if best.status == "solved" else (
        f"initial guess: {label}, {length:.1f} m long, footprint overlap {cand.collision:.2f} m^2")
    diag = make_diagnostics(target, best.violations, best.info, scene.pose_violations(goal), records, best.status,
                            best.solver_status, best.iterations, note=note)
    return SignedResult(
        success=best.status == "solved", status=best.status, solver_status=best.solver_status,
        iterations=sum(a.iterations for a in tries), solve_time=sum(a.solve_time for a in tries),
        build_time=sum(a.record.build_time for a in tries), cost=best.cost, N=N, trajectory=traj,
        grounded=gear_grounded(scene, traj), knots=knots, guess=guess_traj, diagnostics=diag,
    )
