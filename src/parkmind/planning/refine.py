"""The whole-task signed-speed OCP step shared by Direct OCP and HA* + OCP.

:func:`refine` runs :func:`parkmind.ocp.signed.solve_signed` from the start at rest to the exact
goal, then judges the gear-split trajectory with the common validator (one grounded segment per
gear, :func:`parkmind.ocp.signed.gear_grounded`). An unsolved OCP is ``ocp_failed`` (or
``budget_exhausted`` when the deadline stopped it); its best iterate is kept as ``trajectory``
for inspection but not validated.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from parkmind.ocp.budgeted import BudgetedIpopt
from parkmind.ocp.sequential import initial_state
from parkmind.ocp.signed import SignedOptions, SignedResult, solve_signed
from parkmind.ocp.transcription import MultipleShooting
from parkmind.planning.interface import Budget, Planner, PlannerResult
from parkmind.scene.scene import Scene

SIGNED_MAX_ITER = 1000  # [-] IPOPT iterations of the whole-task OCP (the planner budget binds first)
SIGNED_MAX_WALL = 3600.0  # [s] IPOPT's own per-call cap; the planner deadline stops it much earlier


@dataclass(frozen=True)
class RefineOptions:
    """Settings of the signed-speed OCP step."""

    signed: SignedOptions = field(default_factory=SignedOptions)
    transcription: MultipleShooting = field(default_factory=MultipleShooting)
    solver: BudgetedIpopt = field(default_factory=lambda: BudgetedIpopt(max_iter=SIGNED_MAX_ITER,
                                                                        max_wall_time=SIGNED_MAX_WALL))


def ocp_diagnostics(res: SignedResult) -> dict:
    """JSON-ready summary of a signed OCP solve."""
    d = res.diagnostics
    return {
        "ocp_status": res.status,
        "solver_status": res.solver_status,
        "iterations": res.iterations,
        "N": res.N,
        "pieces": max((t.pieces for t in d.tries), default=0),
        "tries": len(d.tries),
        "solve_time": res.solve_time,
        "build_time": res.build_time,
        "gears": len(res.grounded),
        "min_clearance": d.min_clearance,
        "summary": d.summary,
    }


def refine(planner: Planner, scene: Scene, guess, budget: Budget, timing: dict, diagnostics: dict,
           options: RefineOptions, *, directions=None, label: str = "guess", raw=None,
           min_length: float = 0.0) -> PlannerResult:
    """Solve the signed OCP from ``guess`` and judge the result (see the module docstring)."""
    if budget.exhausted:
        return planner.failure("budget_exhausted", f"time budget of {budget.seconds:.3g} s used up before the OCP",
                               timing, diagnostics=diagnostics, raw=raw)
    t0 = time.perf_counter()
    res = solve_signed(scene, initial_state(scene), None, guess, options.signed, directions=directions,
                       transcription=options.transcription, solver=options.solver, label=label,
                       min_length=min_length)
    timing = {**timing, "ocp": time.perf_counter() - t0, "solver": res.solve_time, "build": res.build_time}
    diag = {**diagnostics, **ocp_diagnostics(res)}
    raw = {"guess": raw, "ocp": res}
    if not res.success:
        status = "budget_exhausted" if budget.exhausted else "ocp_failed"
        why = f"time budget of {budget.seconds:.3g} s exhausted; " if status == "budget_exhausted" else ""
        return planner.failure(status, f"{why}signed OCP {res.status}: {res.diagnostics.summary}", timing,
                               trajectory=res.trajectory, grounded=res.grounded, diagnostics=diag,
                               segments=(res,), raw=raw)
    msg = f"validated: signed OCP, N={res.N}, {res.gear_changes} gear change(s), {res.trajectory.duration:.1f} s"
    return planner.judged(scene, res.trajectory, res.grounded, timing, diagnostics=diag, segments=(res,), raw=raw,
                          message=msg)
