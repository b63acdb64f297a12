"""``solve_segment``: one segment OCP of the paper (eq. 8) from a grounded segment (Algorithm 1).

Pipeline per call: Dubins guess candidates (:mod:`parkmind.ocp.guess`) -> bounded retry schedule
-> per try: knot guess, nearby convex pieces, hyperplane warm start, cached NLP
(:mod:`parkmind.ocp.transcription`), solve, independent checks (:mod:`parkmind.ocp.evaluate`).
The first try that passes every check is returned; otherwise the least-violating try, with
diagnostics. Design choices and constants are explained in ``docs/ocp.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from parkmind.deadline import current_deadline
from parkmind.kinematics import Bicycle, model_for
from parkmind.ocp import guesses
from parkmind.ocp.evaluate import blocked_terminal_region, make_diagnostics
from parkmind.ocp.guess import PathGuess
from parkmind.ocp.nlp_try import SolvedTry, TryStart, from_iterate, knot_trajectory, select_pieces, solve_try
from parkmind.ocp.result import SegmentResult, TryRecord
from parkmind.ocp.solvers import Ipopt
from parkmind.ocp.transcription import MultipleShooting, weight_names

D_SAFE = 0.05  # [m] required footprint clearance d_safe (paper eq. 8)
N_BUCKETS = (15, 20, 25, 30, 35, 40, 50, 60, 70, 80, 100, 120)  # interval counts (NLP structures)
MAX_STEP_CAP = 0.35  # [m] largest travel per interval whatever the budget allows
STEP_SLACK = 1.25  # [-] a try allows at least this x (guess length / N) of travel per interval
HULL_BULGE_FACTOR = 1.1  # [-] the a b / (a + b) bound is ~8 % low (ends extend by step / 2; measured)


@dataclass(frozen=True)
class CostWeights:
    """Weights of the stage cost l (eq. 8) and of the extra terms, in SI units.

    The stage terms are integrated over time (``sum dt * w * q^2``), so the cost does not depend
    on N; the terminal penalty uses the grounded ``w_pos``/``w_theta`` (eq. 6)."""

    w_a: float = 0.5  # acceleration^2
    w_steer_rate: float = 1.0  # steering rate^2
    w_delta: float = 0.2  # steering angle^2
    w_v: float = 0.5  # velocity^2; with w_time sets the nominal speed sqrt(w_time / w_v) = 1 m/s
    w_time: float = 0.5  # horizon T (free final time)
    w_slack: float = 1.0e3  # obstacle slack, linear (exact penalty) [1/m]
    w_slack2: float = 1.0e4  # obstacle slack, quadratic [1/m^2]
    w_stop: float = 10.0  # terminal speed^2 (stop penalty of Phi_i; v_T = 0 is also a bound)
    w_plane: float = 1.0e-3  # proximal term keeping hyperplane variables near their warm start
    w_yaw_accel: float = 1.0  # yaw acceleration^2 (models that turn in place)
    w_yaw_rate: float = 0.2  # yaw rate^2 (models that turn in place)

    def vector(self, model=None) -> np.ndarray:
        """The weights in the NLP's parameter order for ``model`` (default: the car)."""
        return np.array([getattr(self, name) for name in weight_names(model or Bicycle())], dtype=float)


@dataclass(frozen=True)
class SegmentOptions:
    """System-defined settings of the segment OCP (the paper leaves them open; see docs/ocp.md)."""

    d_safe: float = D_SAFE  # [m] clearance required at every knot
    piece_margin: float = 1.5  # [m] a knot includes the pieces this close to a nearby guess footprint
    window_length: float = 1.0  # [m] "nearby": guess knots within this path length of the knot
    inter_knot_budget: float = 0.04  # [m] allowed conservatism of the hull rows between knots
    max_step: float | None = None  # [m] largest travel per interval |v_t| dt; None: from the budget
    step_length: float | None = None  # [m] guess length per interval when N is chosen; None: 0.8 max_step
    n_min: int = 15  # intervals, lower clamp
    n_max: int = 80  # intervals, upper clamp (first tries)
    n_max_retry: int = 120  # intervals, upper clamp of the "longer horizon" retry
    radius_factors: tuple[float, ...] = (1.0, 1.3, 1.8)  # Dubins radii, x R_min
    v_nominal: float = 1.0  # [m/s] cruise speed of the guess
    accel_fraction: float = 0.5  # guess acceleration, x max_accel
    time_bounds: tuple[float, float] = (0.3, 4.0)  # T in [lo, hi] x T_guess
    min_dt: float = 0.02  # [s] lower bound on T / N
    max_tries: int = 3  # solver calls per segment (retry rule, see docs)
    time_budget: float = 60.0  # [s] safety net: no new try once the tries' solver time reaches this (iterations bind first)
    retry_n_factor: float = 1.5  # "longer horizon" retry: N and T_hi scaled by this
    weights: CostWeights = field(default_factory=CostWeights)
    slack_tol: float = 1.0e-3  # [m] knot clearance may fall short of the margin by this
    overlap_tol: float = 1.0e-6  # [m] sweep penetration tolerated between knots
    terminal_pos_tol: float = 1.0e-3  # [m] beyond r_i (or from p_g for the final segment)
    terminal_heading_tol: float = 1.0e-3  # [rad] beyond the heading tolerance
    stop_tol: float = 1.0e-3  # [m/s] |v_T|
    dynamics_tol: float = 1.0e-4  # largest dynamics defect
    bounds_tol: float = 1.0e-4  # relative excess over actuator limits
    check_substeps: int = 4  # sweep poses per interval in the checks

    def resolved(self, vehicle) -> "SegmentOptions":
        """These options with ``max_step`` and ``step_length`` filled in for ``vehicle``.

        Between knots t-1 and t one hyperplane clears both footprints, i.e. their convex hull.
        On the inner side of a turn the hull exceeds the swept footprint by at most
        ``k * kappa_max * step`` with ``k = a b / (a + b)`` (``a``, ``b`` the rear and front
        overhang of the body from the rear axle, where the inner side is nearest the turning
        centre); ``max_step`` keeps that within ``inter_knot_budget`` (docs/ocp.md)."""
        max_step = self.max_step if self.max_step is not None else model_for(vehicle).max_step_for_budget(
            vehicle, self.inter_knot_budget, MAX_STEP_CAP, HULL_BULGE_FACTOR)
        step_length = self.step_length if self.step_length is not None else 0.8 * max_step
        return replace(self, max_step=float(max_step), step_length=float(step_length))

    def __post_init__(self) -> None:
        if self.d_safe < 0.0:
            raise ValueError(f"d_safe must be >= 0, got {self.d_safe}")
        if not 2 <= self.n_min <= self.n_max:
            raise ValueError(f"need 2 <= n_min <= n_max, got {self.n_min}, {self.n_max}")
        if self.max_tries < 1:
            raise ValueError(f"max_tries must be >= 1, got {self.max_tries}")


def choose_n(length: float, options: SegmentOptions, cap: int | None = None) -> int:
    """Intervals for a guess of ``length`` [m]: about ``step_length`` each, clamped to
    [n_min, cap] (default ``n_max``) and rounded up to the next of :data:`N_BUCKETS` when that stays
    within the cap (fewer distinct NLP structures to build)."""
    cap = options.n_max if cap is None else cap
    n = int(min(cap, max(options.n_min, math.ceil(length / options.step_length))))
    up = next((b for b in N_BUCKETS if b >= n), n)
    return up if up <= cap else n


def _check_inputs(scene, x_init, seg) -> np.ndarray:
    model = model_for(scene.vehicle)
    x = np.asarray(x_init, dtype=float).ravel()
    if x.shape != (model.nx,) or not np.all(np.isfinite(x)):
        raise ValueError(f"x_init must be {model.nx} finite numbers [{', '.join(model.state_names)}], got {x_init!r}")
    guesses.check_supported(scene.vehicle)
    if seg.mode not in ("forward", "reverse"):
        raise ValueError(f"segment mode must be 'forward' or 'reverse', got {seg.mode!r}")
    return x


def _fresh_start(scene, x_init, cands, ci: int, N: int, factor: float, extended: bool, reason: str, options) -> TryStart:
    veh = scene.vehicle
    k = guesses.knots(cands[ci], N, x_init, veh, options.v_nominal, options.accel_fraction * veh.max_accel)
    t_lo = max(options.time_bounds[0] * k.T, options.min_dt * N)
    t_hi = max(options.time_bounds[1] * k.T * factor, t_lo + 1.0)
    # a fixed (user-chosen) N too small for the path at max_step would make the OCP infeasible
    max_step = max(options.max_step, STEP_SLACK * cands[ci].length / N)
    return TryStart(ci, k.X, k.U, k.T, (t_lo, t_hi), select_pieces(scene, k.X[:, :3], options), extended, reason, max_step)



def _next_start(scene, x_init, att: SolvedTry, start: TryStart, cands, transcription, options) -> TryStart | None:
    """The retry rule (docs/ocp.md), or None when the schedule is exhausted.

    1. collision and the iterate came near pieces its knots did not include -> re-solve from the
       iterate with them added;
    2. collision -> the next Dubins candidate (another turning radius);
    3. otherwise (iteration limit, solver failure, terminal miss) -> once a longer horizon
       (``retry_n_factor`` x N and x the T bound) on the same guess, then the next candidate."""
    N = len(start.U)
    if att.status == "collision":
        widened = from_iterate(scene, start, att, options)
        if widened is not None:
            return widened
    if att.status != "collision" and not start.extended and transcription.N is None:
        n = max(choose_n(options.retry_n_factor * N * options.step_length, options, options.n_max_retry), N + 1)
        return _fresh_start(scene, x_init, cands, start.cand, n, options.retry_n_factor, True,
                            "longer horizon (more intervals, larger T bound)", options)
    if start.cand + 1 < len(cands):
        ci = start.cand + 1
        n = transcription.N or choose_n(cands[ci].length, options)
        return _fresh_start(scene, x_init, cands, ci, n, 1.0, False, f"next {cands[ci].label}", options)
    return None


def solve_segment(
    scene,
    x_init,
    seg,
    options: SegmentOptions = SegmentOptions(),
    *,
    transcription: MultipleShooting = MultipleShooting(),
    solver=Ipopt(),
) -> SegmentResult:
    """Solve the OCP of grounded segment ``seg`` from state ``x_init`` (the model's state; the car:
    ``[x, y, theta, v, delta]``)
    (local frame; the previous segment's final state, including v and delta).

    Non-convergence and infeasibility are statuses of the returned :class:`SegmentResult`, never
    exceptions; :class:`parkmind.errors.SolverError` only when the back end cannot be set up.
    ``solve_time`` and ``iterations`` are summed over all tries.
    """
    x_init = _check_inputs(scene, x_init, seg)
    options = options.resolved(scene.vehicle)
    cands = guesses.candidates(scene, x_init[:3], seg.anchor.as_array(), seg.direction, options.radius_factors)
    blocked = blocked_terminal_region(scene, seg)
    if blocked:
        return _blocked_result(scene, x_init, seg, cands[0], blocked, options, transcription)
    n0 = transcription.N or choose_n(cands[0].length, options)
    start = _fresh_start(scene, x_init, cands, 0, n0, 1.0, False, cands[0].label, options)
    attempts: list[SolvedTry] = []
    spent = 0.0
    deadline = current_deadline()
    while (start is not None and len(attempts) < options.max_tries and spent < options.time_budget
           and not (attempts and deadline.expired())):
        cand = cands[start.cand]
        att = solve_try(scene, x_init, seg, cand, start, float(cand.poses[-1, 2]), options, transcription, solver)
        attempts.append(att)
        spent += att.solve_time
        if att.status == "solved":
            break
        start = _next_start(scene, x_init, att, start, cands, transcription, options)
    best = next((a for a in attempts if a.status == "solved"), None) or min(attempts, key=lambda a: a.score)
    traj = knot_trajectory(best.sol["X"], best.sol["U"], best.sol["T"], seg.index, scene.vehicle.kinematics)
    tries = [a.record for a in attempts]
    diag = make_diagnostics(
        seg, best.violations, best.info, scene.pose_violations(seg.anchor), tries, best.status, best.solver_status,
        best.iterations, note="" if best.status == "solved" else _guess_note(x_init, seg, best.record),
    )
    return SegmentResult(
        success=best.status == "solved",
        status=best.status,
        solver_status=best.solver_status,
        iterations=sum(a.iterations for a in attempts),
        solve_time=sum(a.solve_time for a in attempts),
        cost=best.cost,
        trajectory=traj,
        diagnostics=diag,
        segment=seg.index,
    )


def _guess_note(x_init, seg, record: TryRecord) -> str:
    dist = float(np.hypot(seg.anchor.x - x_init[0], seg.anchor.y - x_init[1]))
    note = (
        f"initial guess: {seg.mode} "
        + (f"Dubins path with R={record.guess_radius:.2f} m" if record.guess_radius > 0 else "Hermite curve")
        + f", {record.guess_length:.1f} m long "
        f"for an anchor {dist:.1f} m away, footprint overlap {record.guess_collision:.2f} m^2"
    )
    if record.guess_length > 2.0 * dist + 3.0:
        note += " (the anchor is hard to reach in one gear from this start: consider a staging anchor or a gear change)"
    return note


def _blocked_result(scene, x_init, seg, cand: PathGuess, blocked, options, transcription) -> SegmentResult:
    """Result for a provably unreachable terminal region: no solve; the trajectory is the guess."""
    N = transcription.N if transcription.N is not None else choose_n(cand.length, options)
    veh = scene.vehicle
    knots = guesses.knots(cand, N, x_init, veh, options.v_nominal, options.accel_fraction * veh.max_accel)
    worst = blocked[0]
    info = {
        "terminal_position_error": math.nan,
        "terminal_heading_error": math.nan,
        "terminal_reached": False,
        "terminal_radius": seg.radius,
        "terminal_heading_tol": seg.heading_tol,
        "min_clearance": float(worst.clearance),
        "min_clearance_step": N,
        "min_clearance_against": f"obstacles[{worst.obstacle}]" if worst.kind == "obstacle" else f"workspace boundary edge {worst.edge}",
        "max_slack": math.nan,
    }
    diag = make_diagnostics(seg, blocked, info, scene.pose_violations(seg.anchor), [], "collision", "not_solved", 0)
    return SegmentResult(
        success=False, status="collision", solver_status="not_solved", iterations=0, solve_time=0.0, cost=math.nan,
        trajectory=knot_trajectory(knots.X, knots.U, knots.T, seg.index, veh.kinematics), diagnostics=diag,
        segment=seg.index,
    )
