"""NLP solver objects (rockit style): pass one to :func:`parkmind.ocp.solve_segment` to swap the
back end without touching the model.

Each solver knows its CasADi ``nlpsol`` plugin name, the option dict, a hashable :meth:`key`
(the cache of built NLPs is keyed on it) and how to read its statistics (:meth:`outcome`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Mapping

Outcome = str  # "converged" | "max_iter" | "failed"


def options_key(options: Mapping[str, Any]) -> str:
    """Canonical JSON of solver options: part of the NLP cache key of a solver object."""
    return json.dumps(dict(options), sort_keys=True, default=repr)


@dataclass(frozen=True)
class Ipopt:
    """IPOPT (interior point, the default). ``extra`` holds further ``ipopt.*`` options by bare
    name, e.g. ``{"mu_strategy": "adaptive"}``."""

    max_iter: int = 150  # converged solves take 10-55 iterations; hopeless ones stop here, deterministically
    tol: float = 1e-6
    acceptable_tol: float = 1e-4
    print_level: int = 0
    linear_solver: str = "mumps"
    max_wall_time: float = 30.0  # [s] per solver call: a safety net only (results must not depend on load)
    mu_strategy: str = "adaptive"  # barrier update; ~3x fewer iterations than "monotone" here
    # MUMPS fill-reducing ordering: 0 = AMD; IPOPT's default 7 ("auto") costs more per iteration on
    # these banded KKT systems for the same iterates (docs/performance.md, benchmarks/ipopt_options.py)
    mumps_pivot_order: int = 0
    extra: Mapping[str, Any] = field(default_factory=dict)

    plugin = "ipopt"

    def options(self) -> dict:
        opts = {
            "ipopt.max_iter": int(self.max_iter),
            "ipopt.tol": float(self.tol),
            "ipopt.acceptable_tol": float(self.acceptable_tol),
            "ipopt.print_level": int(self.print_level),
            "ipopt.linear_solver": self.linear_solver,
            "ipopt.max_wall_time": float(self.max_wall_time),
            "ipopt.mu_strategy": self.mu_strategy,
            "ipopt.mumps_pivot_order": int(self.mumps_pivot_order),
            "ipopt.sb": "yes",
            "print_time": False,
        }
        opts.update({f"ipopt.{k}": v for k, v in self.extra.items()})
        return opts

    def key(self) -> str:
        return "ipopt:" + options_key(self.options())

    def outcome(self, stats: Mapping[str, Any]) -> Outcome:
        status = str(stats.get("return_status", ""))
        if status in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
            return "converged"
        if status in ("Maximum_Iterations_Exceeded", "Maximum_CpuTime_Exceeded", "Maximum_WallTime_Exceeded"):
            return "max_iter"
        return "failed"


@dataclass(frozen=True)
class CasadiSolver:
    """Any CasADi ``nlpsol`` plugin with its raw option dict, e.g.
    ``CasadiSolver("sqpmethod", {"qpsol": "qrqp", "max_iter": 100})``."""

    plugin: str
    opts: Mapping[str, Any] = field(default_factory=dict)

    def options(self) -> dict:
        opts = {"print_time": False}
        opts.update(self.opts)
        return opts

    def key(self) -> str:
        return f"{self.plugin}:" + options_key(self.options())

    def outcome(self, stats: Mapping[str, Any]) -> Outcome:
        if stats.get("success"):
            return "converged"
        status = str(stats.get("return_status", "")).lower()
        if "max" in status and "iter" in status:
            return "max_iter"
        return "failed"
