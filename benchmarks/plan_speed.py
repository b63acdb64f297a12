"""Speed of ``solve_plan`` (grounding + sequential segment OCPs + validation) per scene family.

Reads plan files (``{"segments": [...]}``, or result JSONs that contain a ``plan``) named
``<scene>.json`` from a directory, solves each ``--repeat`` times in one process (the first
call pays the NLP builds, later calls hit the solver cache) and prints, per family, the
median wall time of a warm call, the split into grounding / segment OCPs (of which NLP solver
time) / validation, and the number of segments. Not a test: run by hand, e.g.

    .venv/bin/python benchmarks/plan_speed.py tests/ocp/plans --repeat 3
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections import defaultdict
from pathlib import Path

from parkmind.io import load_scene
from parkmind.ocp.sequential import solve_plan
from parkmind.plan.schema import parse_plan


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", type=Path, help="directory of <scene>.json plan or result files")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rows = []
    for path in sorted(args.plans.glob("*.json")):
        scene = load_scene(path.stem)
        data = json.loads(path.read_text())
        if "plan" in data and (not data.get("success") or data["plan"] is None):
            continue  # a result file of a run that did not validate: no plan to time
        plan = parse_plan(data["plan"] if "plan" in data else data, scene, source=str(path))
        walls, parts, ok = [], None, True
        for r in range(args.repeat):
            t0 = time.perf_counter()
            res = solve_plan(scene, plan)
            walls.append(time.perf_counter() - t0)
            ok = ok and res.success
            parts = res.timing
        warm = walls[1:] or walls
        rows.append((scene.family, scene.name, len(plan), ok, walls[0], statistics.median(warm), parts))
        print(f"{scene.name:16s} {len(plan)} seg  {'valid' if ok else 'FAIL '}  cold {walls[0]:6.2f} s  "
              f"warm {statistics.median(warm):6.3f} s  (solver {parts['solver']:.3f}, validation {parts['validation']:.3f})",
              flush=True)
    by = defaultdict(list)
    for row in rows:
        by[row[0]].append(row)
    print("\n| family | plans | segments | validated | warm solve+validate median [s] | solver [s] | validation [s] |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for fam, rs in sorted(by.items()):
        print(f"| {fam} | {len(rs)} | {statistics.median(r[2] for r in rs):.0f} | {sum(r[3] for r in rs)}/{len(rs)} | "
              f"{statistics.median(r[5] for r in rs):.3f} | {statistics.median(r[6]['solver'] for r in rs):.3f} | "
              f"{statistics.median(r[6]['validation'] for r in rs):.3f} |")
    allw = [r[5] for r in rows]
    if allw:
        print(f"\nall: {len(rows)} plans, warm median {statistics.median(allw):.3f} s, "
              f"3-segment plans: {[round(r[5], 3) for r in rows if r[2] == 3]}")


if __name__ == "__main__":
    main()
