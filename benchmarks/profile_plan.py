"""Where a ``parkmind plan`` run spends its time, per phase: cProfile over built-in scenes.

Each scene runs in a fresh interpreter (as one ``parkmind plan`` run: cold NLP cache, cold
decider model) under :mod:`cProfile`; the cumulative times of the functions that start each phase
are summed per phase and over the scenes, and the functions with the most own time are listed.
Phases (cumulative, so nested phases are part of their parent):

* decider: ``propose`` in all; of it ``model`` (free space, candidates, graph: once per scene and
  knowledge override) and ``search`` (the A* over the candidate graph), and the screens/exact
  tests (``FreeSpace.free_many``, ``Connector`` reach tests) wherever they are called;
* OCP: ``solve_segment`` in all; of it ``build_nlp`` (CasADi NLP + IPOPT set-up, cached per
  structure), the IPOPT calls (``casadi.Function.__call__``), the Dubins guesses and the
  independent per-try checks (``evaluate_iterate``);
* grounding (Algorithm 1) and the independent validation (``validate``).

The profiler's clock is ``time.process_time`` (CPU seconds of this process, so other load on a
shared machine does not count). cProfile inflates Python-heavy phases (the decider) more than
C++ ones (IPOPT): read the split, not the absolute numbers. Not a test: run by hand, e.g.

    .venv/bin/python benchmarks/profile_plan.py --scenes bay-reverse-01,parallel-01 --out /tmp/profile.md
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import subprocess
import sys
import time
from pathlib import Path

DEFAULT_SCENES = ("bay-reverse-01,parallel-01,garage-01,angled-01,l-corridor-01,dead-end-01,"
                  "aisle-exit-01,clutter-01")

# phase -> (path suffix, function name) pairs whose cumulative time is the phase
PHASES = {
    "decider: propose": [("decision/geometric/decider.py", "propose")],
    "decider: model": [("decision/geometric/decider.py", "model")],
    "decider: search": [("decision/geometric/planner.py", "search")],
    "decider: free_many": [("decision/geometric/reach.py", "free_many")],
    "decider: feedback": [("decision/geometric/decider.py", "feedback")],
    "grounding": [("ocp/grounding.py", "ground_plan")],
    "OCP: solve_segment": [("ocp/segment.py", "solve_segment")],
    "OCP: build_nlp": [("ocp/transcription.py", "build_nlp")],
    "OCP: IPOPT": [("casadi/casadi.py", "__call__")],
    "OCP: guesses": [("ocp/guess.py", "path_candidates")],
    "OCP: checks": [("ocp/evaluate.py", "evaluate_iterate")],
    "validation": [("validation/validator.py", "validate")],
}


def child(scene_name: str, budget: float) -> dict:
    """Profile one planning run in this process; the phase times and the top functions."""
    from parkmind.io import load_scene
    from parkmind.planning.request import PlanRequest, plan_scene

    scene = load_scene(scene_name)
    profiler = cProfile.Profile(time.process_time)  # CPU seconds: other users of the machine do not count
    cpu0, wall0 = time.process_time(), time.perf_counter()
    profiler.enable()
    outcome = plan_scene(scene, PlanRequest(budget=budget))
    profiler.disable()
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    stats = pstats.Stats(profiler).stats  # (file, line, name) -> (cc, nc, tt, ct, callers)
    phases = {}
    for phase, keys in PHASES.items():
        total = 0.0
        for (path, _line, name), (_cc, _nc, _tt, ct, _callers) in stats.items():
            if any(path.replace(os.sep, "/").endswith(suffix) and name == fn for suffix, fn in keys):
                total += ct  # recursive functions: ct already excludes re-entries
        phases[phase] = total
    top = sorted(((tt, f"{Path(path).parent.name}/{Path(path).name}:{name}") for (path, _l, name), (_c, _n, tt, _ct, _cl)
                  in stats.items()), reverse=True)[:25]
    return {"scene": scene_name, "success": outcome.success, "cpu": cpu, "wall": wall, "phases": phases,
            "top": [(name, tt) for tt, name in top]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default=DEFAULT_SCENES, help="comma-separated built-in names (or scene files)")
    ap.add_argument("--budget", type=float, default=120.0, help="planning budget per run [s]")
    ap.add_argument("--out", type=Path, help="write the markdown summary here (default: stdout only)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(args.child, args.budget)))
        return
    runs = []
    for name in [s.strip() for s in args.scenes.split(",") if s.strip()]:
        done = subprocess.run([sys.executable, __file__, "--child", name, "--budget", str(args.budget)],
                              capture_output=True, text=True, check=False)
        if done.returncode != 0:
            print(f"{name}: crashed\n{done.stderr[-2000:]}", file=sys.stderr)
            continue
        run = json.loads(done.stdout.strip().splitlines()[-1])
        runs.append(run)
        print(f"{name:16s} {'validated' if run['success'] else 'FAILED   '} cpu {run['cpu']:6.2f} s  "
              + "  ".join(f"{k.split(': ')[-1]} {v:.2f}" for k, v in run["phases"].items()), file=sys.stderr, flush=True)
    lines = [f"cProfile of `parkmind plan` (geometric decider, shipped knowledge, budget {args.budget:g} s), "
             f"{len(runs)} built-in scenes, one fresh process each; CPU seconds under the profiler "
             "(cumulative per phase; nested phases overlap).", ""]
    lines += ["| scene | validated | CPU [s] | " + " | ".join(PHASES) + " |", "| --- " * (3 + len(PHASES)) + "|"]
    for run in runs:
        lines.append(f"| {run['scene']} | {'yes' if run['success'] else 'no'} | {run['cpu']:.2f} | "
                     + " | ".join(f"{run['phases'][p]:.2f}" for p in PHASES) + " |")
    total_cpu = sum(r["cpu"] for r in runs) or 1.0
    lines.append(f"| **all** | {sum(r['success'] for r in runs)}/{len(runs)} | {total_cpu:.2f} | "
                 + " | ".join(f"{sum(r['phases'][p] for r in runs):.2f} ({100 * sum(r['phases'][p] for r in runs) / total_cpu:.0f} %)"
                              for p in PHASES) + " |")
    own: dict[str, float] = {}
    for run in runs:
        for name, tt in run["top"]:
            own[name] = own.get(name, 0.0) + tt
    lines += ["", "Functions with the most own time (summed over the scenes' top 25):", "",
              "| function | own time [s] | share of CPU |", "| --- | --- | --- |"]
    for name, tt in sorted(own.items(), key=lambda kv: -kv[1])[:20]:
        lines.append(f"| `{name}` | {tt:.2f} | {100 * tt / total_cpu:.0f} % |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out is not None:
        args.out.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
