"""The geometric decider in the online loop: built-in suite and TPCAP cases.

For every scene: ``parkmind.decision.online.run_online(scene, GeometricDecider(), OnlineOptions())``
(at most 3 attempts: decide -> ground -> solve_plan -> validate -> feedback -> revise). Reports
per scene the outcome, attempts used, the plan structure of each attempt and wall times; per
family the success rate, mean attempts and median wall time; and the decider's proposal time.

Not a test: run by hand (it solves a few hundred segment OCPs)::

    .venv/bin/python benchmarks/geometric_decider.py                    # built-in suite + TPCAP
    .venv/bin/python benchmarks/geometric_decider.py --suite builtin --jobs 2
    .venv/bin/python benchmarks/geometric_decider.py --scenes parallel-03 Case4 --verbose
    .venv/bin/python benchmarks/geometric_decider.py --no-feedback     # the "w/o feedback" ablation
    .venv/bin/python benchmarks/geometric_decider.py --json out.json   # per-attempt records
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

TPCAP_DIR = Path("/work/shared/data/tpcap")


def scene_specs(suite: str, names: list[str] | None) -> list[str]:
    from parkmind.scene.builtin import builtin_names

    tpcap = [str(TPCAP_DIR / f"Case{i}.csv") for i in range(1, 13)]
    if names:
        return [str(TPCAP_DIR / f"{n}.csv") if n.startswith("Case") else n for n in names]
    return (builtin_names() if suite in ("all", "builtin") else []) + (tpcap if suite in ("all", "tpcap") else [])


def run_one(spec: str, feedback: bool, max_attempts: int, options: dict, joint_depth: int = 1) -> dict:
    from parkmind.decision.geometric import GeometricDecider
    from parkmind.decision.online import OnlineOptions, run_online
    from parkmind.io import load_scene
    from parkmind.ocp.sequential import PlanOptions

    scene = load_scene(spec)
    decider = GeometricDecider(options)
    t0 = time.perf_counter()
    online = OnlineOptions(max_attempts=max_attempts, feedback=feedback, plan=PlanOptions(joint_depth=joint_depth))
    res = run_online(scene, decider, online)
    wall = time.perf_counter() - t0
    attempts = []
    for a in res.attempts:
        plan = a.proposal.plan
        sig = "-" if plan is None else "".join("F" if s.mode == "forward" else "R" for s in plan.segments)
        attempts.append({
            "signature": sig,
            "status": a.result.status if a.result is not None else "no_plan",
            "message": (a.result.message if a.result is not None else a.proposal.error or "")[:1500],
            "decide": a.timing["decide"],
            "solve": a.timing["solve"],
            "notes": list(a.proposal.notes),
            "feedback": a.feedback.text if a.feedback is not None else None,
            "anchors": None if plan is None else [[s.anchor.x, s.anchor.y, s.anchor.theta] for s in plan.segments],
        })
    m = res.final.metrics if (res.success and res.final is not None) else None
    return {
        "scene": scene.name, "family": scene.family, "success": res.success, "attempts": len(res.attempts),
        "wall": wall, "attempt_records": attempts,
        "gear_shifts": None if m is None else m.gear_shifts,
        "path_length": None if m is None else m.path_length,
    }


def summarize(rows: list[dict]) -> str:
    lines = []
    fams: dict[str, list[dict]] = {}
    for r in rows:
        fams.setdefault(r["family"], []).append(r)
    lines.append(f"{'family':<12} {'ok':>6} {'rate':>6} {'attempts':>9} {'wall med [s]':>13} {'decide med [s]':>15}")
    total_ok = 0
    for fam in sorted(fams):
        rs = fams[fam]
        ok = sum(r["success"] for r in rs)
        total_ok += ok
        att = statistics.mean(r["attempts"] for r in rs)
        wall = statistics.median(r["wall"] for r in rs)
        dec = statistics.median(a["decide"] for r in rs for a in r["attempt_records"])
        lines.append(f"{fam:<12} {ok:>3}/{len(rs):<2} {ok / len(rs):>6.0%} {att:>9.2f} {wall:>13.1f} {dec:>15.2f}")
    builtin = [r for r in rows if r["family"] != "tpcap"]
    tp = [r for r in rows if r["family"] == "tpcap"]
    if builtin:
        ok = sum(r["success"] for r in builtin)
        lines.append(f"built-in suite: {ok}/{len(builtin)} = {ok / len(builtin):.1%} (target >= 90 %)")
    if tp:
        ok = sum(r["success"] for r in tp)
        lines.append(f"TPCAP: {ok}/{len(tp)} (target >= 10)")
    decides = [a["decide"] for r in rows for a in r["attempt_records"]]
    if decides:
        lines.append(f"proposal time: median {statistics.median(decides):.2f} s, max {max(decides):.2f} s "
                     f"over {len(decides)} proposals")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", choices=("all", "builtin", "tpcap"), default="all")
    ap.add_argument("--scenes", nargs="*", help="built-in names or CaseN (TPCAP)")
    ap.add_argument("--no-feedback", action="store_true", help="the 'w/o failure feedback' ablation")
    ap.add_argument("--attempts", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=1, help="scenes solved in parallel processes")
    ap.add_argument("--option", action="append", default=[], help="GeometricOptions override key=value (JSON value)")
    ap.add_argument("--joint-depth", type=int, default=1, help="PlanOptions.joint_depth (docs/ocp.md; 0: off)")
    ap.add_argument("--json", type=Path, help="write per-scene records here")
    ap.add_argument("--verbose", action="store_true", help="print every attempt's notes and feedback")
    args = ap.parse_args(argv)
    options = {}
    for item in args.option:
        key, _, value = item.partition("=")
        options[key] = json.loads(value)
    specs = scene_specs(args.suite, args.scenes)
    rows = []
    t0 = time.perf_counter()
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            futures = [pool.submit(run_one, s, not args.no_feedback, args.attempts, options, args.joint_depth) for s in specs]
            for f in futures:
                rows.append(f.result())
                _print_row(rows[-1], args.verbose)
    else:
        for s in specs:
            rows.append(run_one(s, not args.no_feedback, args.attempts, options, args.joint_depth))
            _print_row(rows[-1], args.verbose)
    print()
    print(summarize(rows))
    print(f"total wall time {time.perf_counter() - t0:.0f} s")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


def _print_row(r: dict, verbose: bool) -> None:
    atts = " | ".join(f"{a['signature']} {a['status']} ({a['decide']:.1f}+{a['solve']:.1f} s)" for a in r["attempt_records"])
    print(f"{'OK ' if r['success'] else 'FAIL'} {r['scene']:<16} {r['attempts']} att {r['wall']:6.1f} s  {atts}", flush=True)
    if verbose:
        for i, a in enumerate(r["attempt_records"]):
            print(f"   attempt {i}: {a['message']}")
            for n in a["notes"]:
                print(f"      note: {n}")
            if a["feedback"]:
                print("      feedback: " + a["feedback"].replace("\n", "\n         "))
    sys.stdout.flush()


if __name__ == "__main__":
    raise SystemExit(main())
