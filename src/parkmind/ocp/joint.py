"""Joint re-solve of two consecutive segments: one NLP over both gears, the cusp left free in T_i.

The paper solves segment OCPs strictly in sequence: segment i ends anywhere in its terminal
region T_i, minimising its own cost, and segment i+1 inherits that state (pose, and the steering
angle the car stopped with). In a confined space that greedy choice can leave segment i+1
nothing feasible, and tightening T_i (backtracking in :mod:`parkmind.ocp.sequential`) helps only
when the anchor itself is the right cusp. :func:`solve_pair` is the fallback after both failed:
segments i and i+1 as one multiple-shooting NLP (the segment OCP's machinery unchanged) with
two phases,

* knots ``1..k-1`` in segment i's gear, ``k+1..N-1`` in segment i+1's gear, the car at rest at
  knot ``k``: the decision's two gears, in its order, with one cusp;
* knot ``k`` in T_i (the square inscribed in its disc, and the heading tolerance), the last knot
  in T_{i+1} with its terminal penalty (eq. 6): the decision's anchors, not moved;
* warm start: segment i's solution, then segment i+1's first Dubins guess out of its end, at
  the same time step.

The solution is cut at the cusp and each part is checked by :func:`evaluate_iterate` as the
segment it stands for, exactly as a sequential solution would be; the pair is kept only if both
pass. Non-convergence is a status (``None`` back, with the joint try's record), never an exception.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from parkmind.ocp.evaluate import classify, evaluate_iterate, make_diagnostics
from parkmind.ocp.guess import PathGuess, knot_guess, path_collision, path_candidates
from parkmind.ocp.result import SegmentResult, TryRecord
from parkmind.ocp.segment import STEP_SLACK, SegmentOptions, _selection, _solve, _Start, _trajectory
from parkmind.ocp.signed import SignedTarget
from parkmind.ocp.solvers import Ipopt
from parkmind.ocp.transcription import MultipleShooting
from parkmind.plan.types import GroundedSegment
from parkmind.scene.pose import wrap_angle

MIN_PHASE = 5  # [-] intervals of the second phase at least


def _near(theta_ref: float, theta: float) -> float:
    """``theta`` unwrapped to within pi of ``theta_ref``."""
    return float(theta_ref + wrap_angle(theta - theta_ref))


def solve_pair(scene, x_init, seg_a: GroundedSegment, seg_b: GroundedSegment, first: SegmentResult,
               options: SegmentOptions = SegmentOptions(), *, transcription: MultipleShooting = MultipleShooting(),
               solver=Ipopt()) -> tuple[tuple[SegmentResult, SegmentResult] | None, TryRecord]:
    """Solve segments ``seg_a`` and ``seg_b`` (consecutive, opposite or equal gears) jointly from
    ``x_init``, warm-started from ``first`` (segment a's sequential solution). Returns
    ``((result_a, result_b), record)`` when both parts pass every check, else ``(None, record)``."""
    veh = scene.vehicle
    options = options.resolved(veh)
    traj = first.trajectory
    Xa = np.column_stack([traj.x, traj.y, traj.theta, traj.v, traj.delta])
    Ua = np.column_stack([traj.a[:-1], traj.steer_rate[:-1]])
    k, Ta = len(Ua), float(traj.t[-1])
    dt = Ta / k
    end_a = Xa[-1]
    cand_b = path_candidates(scene, end_a[:3], seg_b.anchor.as_array(), seg_b.direction, options.radius_factors)[0]
    T_b = knot_guess(cand_b, MIN_PHASE, end_a, veh, options.v_nominal, options.accel_fraction * veh.max_accel).T
    n_b = int(min(options.n_max_retry, max(MIN_PHASE, math.ceil(T_b / dt))))
    kb = knot_guess(cand_b, n_b, end_a, veh, options.v_nominal, options.accel_fraction * veh.max_accel)
    X = np.vstack([Xa, kb.X[1:]])
    U = np.vstack([Ua, kb.U])
    T = Ta + kb.T
    N = len(U)
    # the cusp: at rest in T_a (the square inscribed in its disc; its heading tolerance)
    th_a = _near(end_a[2], seg_a.anchor.theta)
    half = seg_a.radius / math.sqrt(2.0)
    lo = np.array([seg_a.anchor.x - half, seg_a.anchor.y - half, th_a - seg_a.heading_tol])
    hi = np.array([seg_a.anchor.x + half, seg_a.anchor.y + half, th_a + seg_a.heading_tol])
    X[k, :3] = np.clip(X[k, :3], lo, hi)
    X[k, 3] = 0.0
    th_b = _near(float(X[-1, 2]), seg_b.anchor.theta)
    target = SignedTarget(seg_b.anchor, w_pos=seg_b.w_pos, w_theta=seg_b.w_theta, index=seg_b.index,
                          rationale=seg_b.rationale, rho=seg_b.rho, radius=seg_b.radius,
                          heading_tol=seg_b.heading_tol, is_final=seg_b.is_final)
    s_knots = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(X[:, :2], axis=0).T))])
    cand = PathGuess(math.nan, 0, s_knots, X[:, :3], X[:, 4], path_collision(scene, X[:, :3]), kind="given")
    t_lo = max(options.time_bounds[0] * T, options.min_dt * N)
    t_hi = max(options.time_bounds[1] * T, t_lo + 1.0)
    max_step = max(options.max_step, STEP_SLACK * s_knots[-1] / N)
    start = _Start(0, X, U, T, (t_lo, t_hi), _selection(scene, X[:, :3], options), False,
                   f"joint re-solve of segments {seg_a.index} and {seg_b.index} (cusp at knot {k} of {N})", max_step,
                   phases=(k, seg_a.direction, seg_b.direction, lo, hi))
    att = _solve(scene, np.asarray(x_init, dtype=float), target, cand, start, th_b, options, transcription, solver)
    if att.status == "collision":  # the iterate came near pieces its knots did not include: once more from it
        near = _selection(scene, att.sol["X"][:, :3], options)
        merged = [a | b for a, b in zip(start.selection, near)]
        if any(len(m) > len(a) for m, a in zip(merged, start.selection)):
            start = replace(start, X=att.sol["X"], U=att.sol["U"], T=att.sol["T"], selection=merged,
                            reason=start.reason + ", re-solved with the pieces its iterate came near")
            att = _solve(scene, np.asarray(x_init, dtype=float), target, cand, start, th_b, options, transcription, solver)
    sol = att.sol
    Tk = float(sol["T"]) * k / N
    parts = (
        (seg_a, {"X": sol["X"][: k + 1], "U": sol["U"][:k], "T": Tk, "S": sol["S"][:k]}, np.asarray(x_init, dtype=float), th_a),
        (seg_b, {"X": sol["X"][k:], "U": sol["U"][k:], "T": float(sol["T"]) - Tk, "S": sol["S"][k:]}, sol["X"][k], th_b),
    )
    results = []
    for seg, part, x0, th in parts:
        violations, info = evaluate_iterate(scene, seg, part, x0, th, replace(options, max_step=max_step),
                                            transcription.integrator, transcription.substeps)
        status = classify(violations, att.outcome)
        if status != "solved":
            return None, att.record
        diag = make_diagnostics(seg, violations, info, scene.pose_violations(seg.anchor), [att.record], status,
                                att.solver_status, att.iterations)
        results.append(SegmentResult(
            success=True, status=status, solver_status=att.solver_status, iterations=att.iterations,
            solve_time=att.solve_time if seg is seg_b else 0.0, cost=att.cost,
            trajectory=_trajectory(part["X"], part["U"], part["T"], seg.index), diagnostics=diag, segment=seg.index,
        ))
    return (results[0], results[1]), att.record
