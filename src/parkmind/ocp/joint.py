"""Joint re-solve of consecutive segments: one NLP over their gears, the stops left free in T_i.

The paper solves segment OCPs strictly in sequence: segment i ends anywhere in its terminal
region T_i, minimising its own cost, and segment i+1 inherits that state (pose, and the steering
angle the car stopped with). In a confined space that greedy choice can leave segment i+1
nothing feasible, and tightening T_i (backtracking in :mod:`parkmind.ocp.sequential`) helps only
when the anchor itself is the right stop. :func:`solve_chain` is the fallback after both failed:
segments i-m..i+1 as one multiple-shooting NLP (the segment OCP's machinery unchanged) with one
phase per segment,

* the knots of phase j in segment j's gear, the car at rest at the knot that ends it: the
  decision's gears, in its order, one stop between consecutive segments;
* each stop inside its segment's T_j (the square inscribed in its disc, and the heading
  tolerance), the last knot in the last segment's region with its terminal penalty (eq. 6): the
  decision's anchors, not moved;
* warm start: the sequential solutions of all but the last segment, then the last segment's first
  Dubins guess out of their end, at the same time step.

The solution is cut at the stops and each part is checked by :func:`evaluate_iterate` as the
segment it stands for, exactly as a sequential solution would be; the chain is kept only if every
part passes. Non-convergence is a status (``None`` back, with the joint try's record), never an
exception.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from parkmind.ocp import guesses
from parkmind.ocp.evaluate import classify, evaluate_iterate, make_diagnostics
from parkmind.ocp.guess import PathGuess, path_collision
from parkmind.ocp.nlp_try import TryStart, from_iterate, knot_trajectory, select_pieces, solve_try
from parkmind.ocp.result import SegmentResult, TryRecord
from parkmind.ocp.segment import STEP_SLACK, SegmentOptions
from parkmind.ocp.signed import SignedTarget
from parkmind.ocp.solvers import Ipopt
from parkmind.ocp.transcription import MultipleShooting
from parkmind.plan.types import GroundedSegment
from parkmind.scene.pose import wrap_angle

MIN_PHASE = 5  # [-] intervals of the last phase at least


def _near(theta_ref: float, theta: float) -> float:
    """``theta`` unwrapped to within pi of ``theta_ref``."""
    return float(theta_ref + wrap_angle(theta - theta_ref))


def _states(result: SegmentResult) -> tuple[np.ndarray, np.ndarray, float]:
    tr = result.trajectory
    return tr.states, tr.controls[:-1], float(tr.t[-1])


def solve_chain(scene, x_init, segs: list[GroundedSegment], solved: list[SegmentResult],
                options: SegmentOptions = SegmentOptions(), *, transcription: MultipleShooting = MultipleShooting(),
                solver=Ipopt()) -> tuple[tuple[SegmentResult, ...] | None, TryRecord]:
    """Solve the consecutive segments ``segs`` jointly from ``x_init``, warm-started from
    ``solved`` (the sequential solutions of all but the last, in order). Returns
    ``(results, record)`` when every part passes every check, else ``(None, record)``."""
    if len(segs) < 2 or len(solved) != len(segs) - 1:
        raise ValueError(f"need >= 2 segments and a solution for each but the last, got {len(segs)} and {len(solved)}")
    veh = scene.vehicle
    options = options.resolved(veh)
    x_init = np.asarray(x_init, dtype=float)
    Xs, Us, T = [x_init[None, :]], [], 0.0
    phases, thetas = [], []
    for seg, res in zip(segs[:-1], solved):
        X, U, Tj = _states(res)
        Xs.append(X[1:])
        Us.append(U)
        T += Tj
        k = sum(len(u) for u in Us)
        th = _near(float(X[-1, 2]), seg.anchor.theta)
        half = seg.radius / math.sqrt(2.0)  # the stop: at rest in the square inscribed in T_j's disc
        lo = np.array([seg.anchor.x - half, seg.anchor.y - half, th - seg.heading_tol])
        hi = np.array([seg.anchor.x + half, seg.anchor.y + half, th + seg.heading_tol])
        phases.append((k, seg.direction, lo, hi))
        thetas.append(th)
    dt = T / sum(len(u) for u in Us)
    last = segs[-1]
    end = Xs[-1][-1]
    cand_b = guesses.candidates(scene, end[:3], last.anchor.as_array(), last.direction, options.radius_factors)[0]
    accel = options.accel_fraction * veh.max_accel
    T_b = guesses.knots(cand_b, MIN_PHASE, end, veh, options.v_nominal, accel).T
    n_b = int(min(options.n_max_retry, max(MIN_PHASE, math.ceil(T_b / dt))))
    kb = guesses.knots(cand_b, n_b, end, veh, options.v_nominal, accel)
    X = np.vstack(Xs + [kb.X[1:]])
    U = np.vstack(Us + [kb.U])
    T += kb.T
    N = len(U)
    phases.append((N, last.direction, None, None))
    for k, _, lo, hi in phases[:-1]:
        X[k, :3] = np.clip(X[k, :3], lo, hi)
        X[k, 3] = 0.0
    th_last = _near(float(X[-1, 2]), last.anchor.theta)
    thetas.append(th_last)
    target = SignedTarget(last.anchor, w_pos=last.w_pos, w_theta=last.w_theta, index=last.index,
                          rationale=last.rationale, rho=last.rho, radius=last.radius,
                          heading_tol=last.heading_tol, is_final=last.is_final)
    s_knots = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(X[:, :2], axis=0).T))])
    cand = PathGuess(math.nan, 0, s_knots, X[:, :3], X[:, 4], path_collision(scene, X[:, :3]), kind="given")
    t_lo = max(options.time_bounds[0] * T, options.min_dt * N)
    t_hi = max(options.time_bounds[1] * T, t_lo + 1.0)
    max_step = max(options.max_step, STEP_SLACK * s_knots[-1] / N)
    stops = ", ".join(str(k) for k, *_ in phases[:-1])
    start = TryStart(0, X, U, T, (t_lo, t_hi), select_pieces(scene, X[:, :3], options), False,
                   f"joint re-solve of segments {segs[0].index}-{last.index} (stops at knots {stops} of {N})", max_step,
                   phases=tuple(phases))
    att = solve_try(scene, x_init, target, cand, start, th_last, options, transcription, solver)
    spent, iterations = att.solve_time, att.iterations
    widened = from_iterate(scene, start, att, options) if att.status == "collision" else None
    if widened is not None:  # the iterate came near pieces its knots did not include: once more from it
        start = replace(widened, reason=f"{start.reason}, then {widened.reason}")
        att = solve_try(scene, x_init, target, cand, start, th_last, options, transcription, solver)
        spent, iterations = spent + att.solve_time, iterations + att.iterations
    record = replace(att.record, solve_time=spent, iterations=iterations)  # both calls, as one try
    sol, dt_sol = att.sol, float(att.sol["T"]) / N
    results, first, x0 = [], 0, x_init
    check = replace(options, max_step=max_step)
    for seg, (k, *_), th in zip(segs, phases, thetas):
        part = {"X": sol["X"][first : k + 1], "U": sol["U"][first:k], "T": dt_sol * (k - first), "S": sol["S"][first:k]}
        violations, info = evaluate_iterate(scene, seg, part, x0, th, check, transcription.integrator,
                                            transcription.substeps)
        status = classify(violations, att.outcome)
        if status != "solved":
            return None, replace(record, status=status)
        diag = make_diagnostics(seg, violations, info, scene.pose_violations(seg.anchor), [record], status,
                                att.solver_status, iterations)
        results.append(SegmentResult(
            success=True, status=status, solver_status=att.solver_status, iterations=iterations,
            solve_time=spent if seg is last else 0.0, cost=att.cost,
            trajectory=knot_trajectory(part["X"], part["U"], part["T"], seg.index, veh.kinematics), diagnostics=diag,
            segment=seg.index,
        ))
        first, x0 = k, sol["X"][k]
    return tuple(results), record


def solve_pair(scene, x_init, seg_a: GroundedSegment, seg_b: GroundedSegment, first: SegmentResult,
               options: SegmentOptions = SegmentOptions(), *, transcription: MultipleShooting = MultipleShooting(),
               solver=Ipopt()) -> tuple[tuple[SegmentResult, SegmentResult] | None, TryRecord]:
    """:func:`solve_chain` of two segments: ``seg_a`` (solved as ``first``) and ``seg_b``."""
    return solve_chain(scene, x_init, [seg_a, seg_b], [first], options, transcription=transcription, solver=solver)
