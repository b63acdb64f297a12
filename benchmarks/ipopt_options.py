"""IPOPT option variants on the same segment OCPs, interleaved in one process, CPU time.

Solves each plan of a folder (``<scene>.json``, as ``benchmarks/plan_speed.py`` reads) with
:func:`parkmind.ocp.sequential.solve_plan` under every solver variant, in rounds (variant A, B,
... then again) so machine drift cancels; the first round only builds the NLPs (each variant has
its own cache entries), later rounds are timed with ``time.process_time``. Per variant: total
CPU of the timed rounds, IPOPT iterations, validated plans, and whether every plan's outcome and
trajectory equal the baseline's (first variant). Not a test: run by hand, e.g.

    .venv/bin/python benchmarks/ipopt_options.py tests/ocp/plans --rounds 3
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from parkmind.io import load_scene
from parkmind.ocp.sequential import PlanOptions, solve_plan
from parkmind.ocp.solvers import Ipopt
from parkmind.plan.schema import parse_plan

VARIANTS = {
    "default (pivot order 7 = auto)": {"mumps_pivot_order": 7},
    "mumps_pivot_order=0 (AMD)": {"mumps_pivot_order": 0},
}
MORE = {  # --all: further orderings (not in docs/performance.md: not measured for lack of time)
    "mumps_pivot_order=2 (AMF)": {"mumps_pivot_order": 2},
    "mumps_pivot_order=6 (QAMD)": {"mumps_pivot_order": 6},
}


def load_plans(folder: Path) -> list:
    plans = []
    for path in sorted(folder.glob("*.json")):
        scene = load_scene(path.stem)
        data = json.loads(path.read_text())
        if "plan" in data and (not data.get("success") or data["plan"] is None):
            continue
        plans.append((scene, parse_plan(data["plan"] if "plan" in data else data, scene, source=str(path))))
    return plans


def fingerprint(result) -> tuple:
    its = tuple(s.iterations for s in result.segments)
    traj = None if result.trajectory is None else np.column_stack([result.trajectory.x, result.trajectory.y])
    return result.success, result.status, its, traj


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", type=Path)
    ap.add_argument("--rounds", type=int, default=3, help="timed rounds (after one build round)")
    ap.add_argument("--all", action="store_true", help="also the orderings in MORE")
    args = ap.parse_args()
    plans = load_plans(args.plans)
    variants = {**VARIANTS, **(MORE if args.all else {})}
    solvers = {name: PlanOptions(solver=Ipopt(mumps_pivot_order=opts.pop("mumps_pivot_order", 0), extra=opts))
               for name, opts in ((n, dict(o)) for n, o in variants.items())}
    cpu = {name: 0.0 for name in solvers}
    its = {name: 0 for name in solvers}
    last = {}
    for rnd in range(args.rounds + 1):
        for scene, plan in plans:
            for name, options in solvers.items():
                t0 = time.process_time()
                result = solve_plan(scene, plan, options)
                if rnd > 0:
                    cpu[name] += time.process_time() - t0
                    its[name] += sum(s.iterations for s in result.segments)
                last[name, scene.name] = fingerprint(result)
    base = next(iter(solvers))
    print(f"{len(plans)} plans x {args.rounds} timed rounds (after a build round), CPU seconds of solve_plan\n")
    print("| variant | CPU [s] | vs default | IPOPT iterations | validated | same outcomes as default |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name in solvers:
        same = all(last[name, s.name][:3] == last[base, s.name][:3] for s, _ in plans)
        validated = sum(last[name, s.name][0] for s, _ in plans)
        print(f"| {name} | {cpu[name]:.2f} | {cpu[name] / cpu[base]:.2f}x | {its[name]} | {validated}/{len(plans)} | "
              f"{'yes' if same else 'NO'} |")


if __name__ == "__main__":
    main()
