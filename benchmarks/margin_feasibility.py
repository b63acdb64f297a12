"""Which scenes does a fine Hybrid A* plan at the OCP's clearance, and with how many gears? (a script, not a test)

    .venv/bin/python benchmarks/margin_feasibility.py [--scenes parallel-03 ...] [--margin 0.05]
        [--gear-penalty 15] [--weight 3] [--search fine|finer] [--budget 120] [--jobs 2]

The segment OCP keeps ``d_safe`` (0.05 m) from every obstacle and the boundary; Hybrid A* and the
certificates of the built-in suite keep only ``safety_margin`` = 0.02 m. This runs the
certificates' ``ha-fine`` search (0.15 m cells, 2.5 deg headings, 0.5 m primitives, 10^6
expansions) with the OCP's margin and a heavy gear-change penalty (so it prefers maneuvers with
few gears), and prints per scene the status, the gear changes and the single-gear pieces of the
path it found: a lower bound on nothing (Hybrid A* is neither complete nor gear-optimal), but
evidence of what a plan of at most 8 single-gear segments (the plan schema's cap) can do.
``no_path`` means the lattice was searched out without reaching the goal.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

from parkmind.bench.certify import fine_search_options, finer_search_options
from parkmind.ocp.segment import D_SAFE
from parkmind.plan.schema import MAX_SEGMENTS
from parkmind.scene.builtin import builtin_names, builtin_scene
from parkmind.search import plan_hybrid_astar

SEARCHES = {"fine": fine_search_options, "finer": finer_search_options}


def one(name: str, margin: float, penalty: float, budget: float, weight: float, search: str) -> tuple:
    options = replace(SEARCHES[search](), safety_margin=margin, gear_change_penalty=penalty, time_budget=budget,
                      heuristic_weight=weight)
    t0 = time.perf_counter()
    r = plan_hybrid_astar(builtin_scene(name), options)
    pieces = len(r.gear_segments) if r.success else None
    return name, r.status, pieces, r.expansions, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", nargs="*", default=None, help="built-in names (default: all 40)")
    ap.add_argument("--margin", type=float, default=D_SAFE, help="[m] clearance kept (default: the OCP's d_safe)")
    ap.add_argument("--gear-penalty", type=float, default=15.0, help="[m] per gear change (default search: 3)")
    ap.add_argument("--budget", type=float, default=120.0, help="[s] per scene")
    ap.add_argument("--weight", type=float, default=3.0, help="heuristic weight (lower: closer to optimal, slower)")
    ap.add_argument("--search", choices=sorted(SEARCHES), default="fine", help="the certificates' ha-fine or ha-finer lattice")
    ap.add_argument("--jobs", type=int, default=1)
    a = ap.parse_args()
    names = a.scenes or builtin_names()
    with ProcessPoolExecutor(a.jobs) as pool:
        n = len(names)
        rows = list(pool.map(one, names, [a.margin] * n, [a.gear_penalty] * n, [a.budget] * n, [a.weight] * n, [a.search] * n))
    print(f"ha-{a.search} search, margin {a.margin:.3f} m, gear-change penalty {a.gear_penalty:g} m, heuristic weight "
          f"{a.weight:g}, budget {a.budget:g} s")
    print(f"{'scene':<16} {'status':<18} {'gears':>5} {'shifts':>6} {'<= cap':>6} {'expansions':>10} {'time [s]':>8}")
    for name, status, pieces, expansions, seconds in rows:
        gears = "-" if pieces is None else str(pieces)
        shifts = "-" if pieces is None else str(pieces - 1)
        fits = "-" if pieces is None else ("yes" if pieces <= MAX_SEGMENTS else "no")
        print(f"{name:<16} {status:<18} {gears:>5} {shifts:>6} {fits:>6} {expansions:>10} {seconds:>8.1f}")


if __name__ == "__main__":
    main()
