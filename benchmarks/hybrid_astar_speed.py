"""Speed and success of Hybrid A* on the built-in suite and the TPCAP cases (a script, not a test).

    .venv/bin/python benchmarks/hybrid_astar_speed.py [--budget 10] [--no-tpcap] [--validate]
        [--profile] [--transition rolling|stop] [--family bay-reverse ...]

Per family: success count, median and p95 wall-clock time of ``plan_hybrid_astar`` (search +
trajectory), the median CPU time (less sensitive to other processes on the machine), median
expansions, gear changes and path length. ``--validate`` also runs the common validator on every
trajectory (counted separately). ``--profile`` prints a cProfile summary over all runs, grouped
by function, so one sees what dominates: collision bounds, analytic expansions, heuristics, the
time parametrisation.
"""

from __future__ import annotations

import argparse
import cProfile
import glob
import io
import os
import pstats
import statistics
import time
from collections import defaultdict

from parkmind.io import load_scene
from parkmind.scene.builtin import builtin_names, family_of
from parkmind.search import HybridAStarOptions, gear_grounded_segments, plan_hybrid_astar

TPCAP_GLOB = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data", "tpcap", "Case*.csv")


def p95(values):
    v = sorted(values)
    return v[min(len(v) - 1, int(round(0.95 * (len(v) - 1))))]


def run(specs, options, validate_runs, profiler):
    rows = []
    for family, spec in specs:
        scene = load_scene(spec)
        c0, w0 = time.process_time(), time.perf_counter()
        if profiler:
            profiler.enable()
        result = plan_hybrid_astar(scene, options)
        if profiler:
            profiler.disable()
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        valid = None
        if validate_runs and result.success:
            from parkmind.validation import validate

            valid = validate(scene, result.trajectory, gear_grounded_segments(scene, result.trajectory)).ok
        rows.append((family, scene.name, result, wall, cpu, valid))
        mark = "" if valid is None else (" valid" if valid else " INVALID")
        print(f"  {scene.name:16s} {result.status:17s} {wall:7.3f} s  exp {result.expansions:6d}  "
              f"gears {result.gear_changes:2d}  {result.transition:7s}{mark}", flush=True)
    return rows


def report(title, rows):
    print(f"\n{title}")
    heads = ("ok", 6), ("median s", 9), ("p95 s", 8), ("cpu med", 8), ("exp med", 8), ("gears", 6), ("length", 7)
    print(f"{'family':14s} " + " ".join(f"{h:>{w}s}" for h, w in heads))
    groups = defaultdict(list)
    for row in rows:
        groups[row[0]].append(row)
    groups["ALL"] = rows
    for family, rs in groups.items():
        ok = [r for r in rs if r[2].success]
        walls = [r[3] for r in rs]
        cpus = [r[4] for r in rs]
        exps = [r[2].expansions for r in rs]
        gears = statistics.mean(r[2].gear_changes for r in ok) if ok else float("nan")
        length = statistics.mean(r[2].path_length for r in ok) if ok else float("nan")
        valid = [r for r in ok if r[5] is not None]
        vtxt = f" ({sum(bool(r[5]) for r in valid)} valid)" if valid else ""
        print(f"{family:14s} {len(ok):>3d}/{len(rs):<2d} {statistics.median(walls):9.3f} {p95(walls):8.3f} "
              f"{statistics.median(cpus):8.3f} {statistics.median(exps):8.0f} {gears:6.2f} {length:7.1f}{vtxt}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, default=10.0, help="time budget per scene [s]")
    ap.add_argument("--no-tpcap", action="store_true")
    ap.add_argument("--validate", action="store_true", help="run the common validator on every trajectory")
    ap.add_argument("--profile", action="store_true", help="cProfile summary over all runs")
    ap.add_argument("--transition", choices=("rolling", "stop"), default="rolling")
    ap.add_argument("--family", nargs="*", help="only these built-in families")
    args = ap.parse_args()
    options = HybridAStarOptions(time_budget=args.budget, transition=args.transition)
    profiler = cProfile.Profile() if args.profile else None
    print(f"options: {options}")

    suite = [(family_of(n), n) for n in builtin_names() if not args.family or family_of(n) in args.family]
    print(f"\nbuilt-in suite ({len(suite)} scenes)")
    rows = run(suite, options, args.validate, profiler)
    report("built-in suite", rows)
    if not args.no_tpcap:
        cases = sorted(glob.glob(TPCAP_GLOB), key=lambda p: int(os.path.basename(p)[4:-4]))
        if cases:
            print(f"\nTPCAP ({len(cases)} cases)")
            report("TPCAP", run([("tpcap", c) for c in cases], options, args.validate, profiler))
        else:
            print(f"\nTPCAP cases not found at {TPCAP_GLOB}")
    if profiler:
        out = io.StringIO()
        stats = pstats.Stats(profiler, stream=out).sort_stats("tottime")
        stats.print_stats(20)
        print("\nprofile (all runs, by own time):\n" + out.getvalue())


if __name__ == "__main__":
    main()
