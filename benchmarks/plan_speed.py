"""Speed of planning: ``compare`` (old vs new code vs Hybrid A*, one process per run, interleaved)
and ``plans`` (``solve_plan`` on stored plans, per scene family).

``compare``: every scene is planned by ``parkmind plan``'s code path
(:func:`parkmind.planning.request.plan_scene`, geometric decider, shipped knowledge) in a fresh
interpreter per run, as in the bench: once with the new code (this checkout), once with the old
code (``--old DIR``: a ``git worktree`` of the commit before, run with ``PYTHONPATH=DIR/src``) and
once with Hybrid A* (new code). The three runs of a scene are interleaved (the order rotates
scene by scene), so machine drift cancels. Per run: wall time of the process (imports included),
CPU time of the process (``getrusage`` of the child: user + system), the planner's own time, the
decider's time, the segment OCP times (IPOPT calls plus NLP builds, per segment), validated or
not, the plan's gear sequence and anchors (to check that the decisions are identical) and the
quality metrics (gear shifts, mean |curvature|). Writes a markdown table and a CSV. E.g.

    git worktree add --detach /tmp/pm-old <old commit>
    .venv/bin/python benchmarks/plan_speed.py compare --old /tmp/pm-old \\
        --suite builtin --tpcap ../shared/data/tpcap --out /tmp/plan_speed

``plans``: reads plan files (``{"segments": [...]}``, or result JSONs that contain a ``plan``) named
``<scene>.json`` from a directory, solves each ``--repeat`` times in one process (the first call
pays the NLP builds, later calls hit the solver cache) and prints, per family, the median wall
time of a warm call and its split. E.g.

    .venv/bin/python benchmarks/plan_speed.py plans tests/ocp/plans --repeat 3

Not a test: run by hand.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"


# -- one run (child process; imports only what old and new code both have) ---------------------
def child(spec: str, planner: str, budget: float) -> dict:
    t0 = time.perf_counter()
    from parkmind.io import load_scene
    from parkmind.planning.request import PlanRequest, plan_scene

    scene = load_scene(spec)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    outcome = plan_scene(scene, PlanRequest(planner=planner, budget=budget))
    plan_cpu, plan_wall = time.process_time() - cpu0, time.perf_counter() - wall0
    data = outcome.data
    segments, decide = [], None
    for attempt in data.get("attempts") or []:
        for seg in attempt.get("segments") or []:
            tries = (seg.get("diagnostics") or {}).get("tries") or []
            segments.append(float(seg.get("solve_time") or 0.0) + sum(float(t.get("build_time") or 0.0) for t in tries))
    if data.get("attempts"):  # se-llm-ocp; a baseline has no decider
        decide = sum(float(a["timing"].get("decide", 0.0)) for a in data["attempts"])
    plan = data.get("plan") or {}
    signature = [(s.get("mode"), [round(float(v), 3) for v in s.get("anchor", [])]) for s in plan.get("segments", [])]
    metrics = data.get("metrics") or {}
    return {"success": bool(data.get("success")), "plan_wall": plan_wall, "plan_cpu": plan_cpu,
            "decide": decide, "segments": segments, "attempts": len(data.get("attempts") or []),
            "plan": signature, "gear_shifts": metrics.get("gear_shifts"),
            "mean_abs_curvature": metrics.get("mean_abs_curvature"), "import_wall": wall0 - t0}


def run_child(src: Path, spec: str, planner: str, budget: float, timeout: float) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    try:
        done = subprocess.run([sys.executable, __file__, "child", spec, "--planner", planner, "--budget", str(budget)],
                              env=env, capture_output=True, text=True, timeout=timeout, check=False)
        out = done.stdout.strip().splitlines()
        row = json.loads(out[-1]) if done.returncode == 0 and out else {"success": False, "crashed": done.stderr[-500:]}
    except subprocess.TimeoutExpired:
        row = {"success": False, "crashed": "timeout"}
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    row["wall"] = time.perf_counter() - t0
    row["cpu"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return row


def _median(values) -> float:
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else float("nan")


def _p95(values) -> float:
    values = sorted(v for v in values if v is not None)
    return values[min(len(values) - 1, int(round(0.95 * (len(values) - 1))))] if values else float("nan")


def compare(args) -> None:
    specs: list[tuple[str, str, str]] = []  # (suite, id, spec)
    if args.suite:
        from parkmind.bench.suite import resolve_suite

        specs += [("tpcap" if e.spec.lower().endswith(".csv") else "builtin", e.id, e.spec)
                  for e in resolve_suite(args.suite)]
    if args.tpcap:
        cases = sorted(Path(args.tpcap).glob("Case*.csv"), key=lambda p: int(p.stem[4:]) if p.stem[4:].isdigit() else 0)
        specs += [("tpcap", p.stem, str(p.resolve())) for p in cases]
    if args.limit:
        specs = specs[: args.limit]
    variants = [("new", SRC, "se-llm-ocp")]
    if args.old:
        variants.append(("old", args.old.resolve() / "src", "se-llm-ocp"))
    if args.hybrid_astar:
        variants.append(("hybrid-astar", SRC, "hybrid-astar"))
    rows = []
    for k, (suite, sid, spec) in enumerate(specs):
        order = variants[k % len(variants):] + variants[: k % len(variants)]
        for name, src, planner in order:
            row = run_child(src, spec, planner, args.budget, args.timeout)
            row.update(suite=suite, scene=sid, code=name)
            rows.append(row)
            segs = row.get("segments") or []
            print(f"{suite:7s} {sid:16s} {name:12s} {'validated' if row.get('success') else 'FAILED   '} "
                  f"wall {row['wall']:6.2f} s  cpu {row['cpu']:6.2f} s  decide {row.get('decide') or 0:6.2f}  "
                  f"segments {len(segs)} (median {_median(segs):.2f} s)", file=sys.stderr, flush=True)
    write_outputs(rows, variants, specs, args)


def write_outputs(rows, variants, specs, args) -> None:
    args.out.mkdir(parents=True, exist_ok=True)
    by = {(r["suite"], r["scene"], r["code"]): r for r in rows}
    with open(args.out / "plan_speed.csv", "w", newline="", encoding="utf-8") as fh:
        fields = ["suite", "scene", "code", "success", "wall", "cpu", "plan_wall", "plan_cpu", "decide", "segments",
                  "attempts", "gear_shifts", "mean_abs_curvature", "plan"]
        w = csv.DictWriter(fh, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({**r, "segments": ";".join(f"{s:.3f}" for s in r.get("segments") or []),
                        "plan": json.dumps(r.get("plan"))})
    names = [v[0] for v in variants]
    lines = [f"`benchmarks/plan_speed.py compare`, budget {args.budget:g} s, one process per run, runs of a scene "
             f"interleaved; wall/CPU of the whole process (imports included); OCP = IPOPT + NLP build per segment.", ""]
    head = "| suite | scene | " + " | ".join(f"{n} ok | {n} wall [s] | {n} CPU [s] | {n} decide [s] | {n} OCP/seg [s]"
                                             for n in names)
    lines += [head + (" | same plan old/new |" if "old" in names else " |"),
              "| --- " * (2 + 5 * len(names) + ("old" in names)) + "|"]
    for suite, sid, _ in specs:
        cells = []
        for n in names:
            r = by.get((suite, sid, n), {})
            segs = r.get("segments") or []
            cells.append(f"{'yes' if r.get('success') else 'no'} | {r.get('wall', float('nan')):.2f} | "
                         f"{r.get('cpu', float('nan')):.2f} | "
                         + ("-" if r.get("decide") is None else f"{r['decide']:.2f}") + " | "
                         + ("-" if not segs else f"{_median(segs):.2f}"))
        same = ""
        if "old" in names:
            a, b = by.get((suite, sid, "old"), {}), by.get((suite, sid, "new"), {})
            same = " | " + ("yes" if a.get("plan") == b.get("plan") and a.get("success") == b.get("success") else "**no**")
        lines.append(f"| {suite} | {sid} | " + " | ".join(cells) + same + " |")
    lines += ["", "| suite | code | validated | median wall [s] | p95 wall [s] | median CPU [s] | p95 CPU [s] | "
                  "median OCP per segment [s] | median gear shifts | median mean abs curvature [1/m] |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for suite in sorted({s for s, _, _ in specs}):
        for n in names:
            rs = [r for r in rows if r["suite"] == suite and r["code"] == n]
            segs = [s for r in rs for s in r.get("segments") or []]
            lines.append(f"| {suite} | {n} | {sum(bool(r.get('success')) for r in rs)}/{len(rs)} | "
                         f"{_median(r['wall'] for r in rs):.2f} | {_p95(r['wall'] for r in rs):.2f} | "
                         f"{_median(r['cpu'] for r in rs):.2f} | {_p95(r['cpu'] for r in rs):.2f} | "
                         f"{_median(segs):.3f} | {_median(r.get('gear_shifts') for r in rs if r.get('success')):.1f} | "
                         f"{_median(r.get('mean_abs_curvature') for r in rs if r.get('success')):.3f} |")
    if "hybrid-astar" in names:
        lines.append("")
        for suite in sorted({s for s, _, _ in specs}):
            ha = _median(r["wall"] for r in rows if r["suite"] == suite and r["code"] == "hybrid-astar")
            ha_cpu = _median(r["cpu"] for r in rows if r["suite"] == suite and r["code"] == "hybrid-astar")
            for n in names:
                if n == "hybrid-astar":
                    continue
                m = _median(r["wall"] for r in rows if r["suite"] == suite and r["code"] == n)
                c = _median(r["cpu"] for r in rows if r["suite"] == suite and r["code"] == n)
                lines.append(f"- {suite}: SE-LLM-OCP ({n}) / Hybrid A* median time ratio: wall {m / ha:.1f}x, "
                             f"CPU {c / ha_cpu:.1f}x")
    text = "\n".join(lines) + "\n"
    (args.out / "plan_speed.md").write_text(text, encoding="utf-8")
    print(text)


# -- stored plans (solve_plan only) ---------------------------------------------------------------
def plans(args) -> None:
    from parkmind.io import load_scene
    from parkmind.ocp.sequential import solve_plan
    from parkmind.plan.schema import parse_plan

    rows = []
    for path in sorted(args.plans.glob("*.json")):
        scene = load_scene(path.stem)
        data = json.loads(path.read_text())
        if "plan" in data and (not data.get("success") or data["plan"] is None):
            continue  # a result file of a run that did not validate: no plan to time
        plan = parse_plan(data["plan"] if "plan" in data else data, scene, source=str(path))
        walls, parts, ok = [], None, True
        for _ in range(args.repeat):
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    c = sub.add_parser("compare", help="old vs new code vs Hybrid A*, one process per run, interleaved")
    c.add_argument("--old", type=Path, help="checkout (git worktree) of the old code")
    c.add_argument("--suite", default="builtin", help="bench suite of built-in scenes ('' for none)")
    c.add_argument("--tpcap", help="folder of TPCAP Case*.csv files")
    c.add_argument("--limit", type=int, help="only the first LIMIT scenes (a documented subset)")
    c.add_argument("--budget", type=float, default=60.0, help="planning budget per run [s] (parkmind plan's default)")
    c.add_argument("--timeout", type=float, default=300.0, help="kill a run after this many seconds")
    c.add_argument("--no-hybrid-astar", dest="hybrid_astar", action="store_false", help="skip the Hybrid A* runs")
    c.add_argument("--out", type=Path, default=Path("out/plan_speed"))
    p = sub.add_parser("plans", help="solve_plan on stored plans, per family")
    p.add_argument("plans", type=Path, help="directory of <scene>.json plan or result files")
    p.add_argument("--repeat", type=int, default=3)
    k = sub.add_parser("child", help=argparse.SUPPRESS)
    k.add_argument("spec")
    k.add_argument("--planner", default="se-llm-ocp")
    k.add_argument("--budget", type=float, default=60.0)
    args = ap.parse_args()
    if args.command == "child":
        print(json.dumps(child(args.spec, args.planner, args.budget)))
    elif args.command == "compare":
        compare(args)
    else:
        plans(args)


if __name__ == "__main__":
    main()
