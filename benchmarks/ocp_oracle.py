"""Diagnosis: can the sequential segment OCPs execute a *good* sparse plan?

For every scene, Hybrid A* (``parkmind.search``) finds a collision-free route; its cusps (one
anchor per gear, ``--fractions 1.0``) or fixed arc-length fractions per gear become a sparse
plan that ``solve_plan`` grounds and solves. A scene that fails here fails for the OCP layer,
whatever the decider proposes. This is a diagnostic of the low-level layer only: the geometric
decider never sees a dense path.

    .venv/bin/python benchmarks/ocp_oracle.py --families dead-end parallel
    .venv/bin/python benchmarks/ocp_oracle.py --scenes garage-03 --fractions 0.5 1.0
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor


def run_one(name: str, fractions: tuple[float, ...]) -> str:
    from parkmind.io import load_scene
    from parkmind.ocp.sequential import solve_plan
    from parkmind.planning.smc_ocp import sparse_plan
    from parkmind.search import HybridAStarOptions, plan_hybrid_astar

    scene = load_scene(name)
    res = plan_hybrid_astar(scene, HybridAStarOptions(time_budget=30.0))
    if not res.success:
        return f"{name:16s} HA* failed: {res.status}"
    plan = sparse_plan(scene, res.trajectory, fractions)
    sig = "".join("F" if s.mode == "forward" else "R" for s in plan.segments)
    t0 = time.perf_counter()
    pr = solve_plan(scene, plan)
    dt = time.perf_counter() - t0
    head = f"{name:16s} {'OK  ' if pr.success else 'FAIL'} {sig:10s} {dt:5.1f} s"
    if pr.success:
        return head
    return head + f"  {pr.message[:400]}"


def main() -> None:
    from parkmind.scene.builtin import builtin_names

    ap = argparse.ArgumentParser()
    ap.add_argument("--families", nargs="*")
    ap.add_argument("--scenes", nargs="*")
    ap.add_argument("--fractions", nargs="*", type=float, default=[1.0])
    ap.add_argument("--jobs", type=int, default=1)
    a = ap.parse_args()
    names = a.scenes or [n for n in builtin_names() if not a.families or any(n.startswith(f) for f in a.families)]
    with ProcessPoolExecutor(a.jobs) as ex:
        for line in ex.map(run_one, names, [tuple(a.fractions)] * len(names)):
            print(line, flush=True)


if __name__ == "__main__":
    main()
