"""Table I planners on the built-in suite and the TPCAP cases (a script, not a test).

    .venv/bin/python benchmarks/baselines.py                     # every planner, all 52 scenes
    .venv/bin/python benchmarks/baselines.py --planners ha-ocp,direct-ocp --suite tpcap --limit 3
    .venv/bin/python benchmarks/baselines.py --out runs.jsonl --resume   # continue an interrupted run
    .venv/bin/python benchmarks/baselines.py --report runs.jsonl [more.jsonl ...]   # table only

Each (planner, scene) run is one ``make_planner(name).plan(scene, budget=...)`` call in this
process (so the NLP structures are built on first use and cached afterwards, as in any
long-lived process; build times are part of the planning time; the cache is cleared when the
process exceeds ``--max-rss-gb``). One JSONL record per run:
planner, scene, family, success, status, message, metrics, timing, diagnostics (without long
summaries), peak and current RSS, the 1-minute load average and the NLP cache statistics. The
table per planner: planning success on the built-in suite and on TPCAP,
then over validated runs the mean gear shifts, mean |kappa|, mean of the per-trajectory max
|dkappa/ds|, mean terminal position / heading error (n/a for Hybrid A*), and the median / p95
planning time over all runs. The decider of se-llm-ocp is the embedded geometric one.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import statistics
import sys
import time
from dataclasses import asdict
from pathlib import Path

from parkmind.io import load_scene
from parkmind.io.results import json_ready
from parkmind.ocp.transcription import cache_info, clear_cache
from parkmind.planning import PLANNERS, make_planner
from parkmind.scene.builtin import builtin_names, family_of

TPCAP_DIR = Path("/work/shared/data/tpcap")
ORDER = ("hybrid-astar", "se-llm-ocp", "smc-ocp", "ha-ocp", "direct-ocp")  # cheap first


def scene_specs(suite: str, limit: int | None) -> list[tuple[str, str]]:
    """(family, spec) pairs: built-in names and TPCAP case files."""
    out = []
    if suite in ("all", "builtin"):
        names = builtin_names()
        out += [(family_of(n), n) for n in (names[:limit] if limit else names)]
    if suite in ("all", "tpcap"):
        cases = sorted(TPCAP_DIR.glob("Case*.csv"), key=lambda p: int(p.stem[4:]))
        out += [("tpcap", str(p)) for p in (cases[:limit] if limit else cases)]
    return out


def _short(diag: dict) -> dict:
    return {k: v for k, v in diag.items() if k not in ("summary", "search_message")}


def record(name: str, family: str, scene, res) -> dict:
    m = res.metrics
    return json_ready({
        "planner": name, "scene": scene.name, "family": family, "success": res.success, "status": res.status,
        "message": res.message[:400],
        "metrics": None if m is None else {k: (v if not (isinstance(v, float) and math.isnan(v)) else None)
                                           for k, v in m.to_dict().items()},
        "timing": res.timing, "diagnostics": _short(res.diagnostics), "attempts": len(res.attempts),
        "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "rss_gb": current_rss_gb(), "load1": os.getloadavg()[0], "nlp_cache": asdict(cache_info()),
    })


def machine() -> str:
    """CPU model, core count, Python: where the numbers come from."""
    model = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def current_rss_gb() -> float:
    """Resident memory of this process [GB] (Linux /proc; 0 elsewhere)."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, ValueError, IndexError):
        return 0.0
    return pages * resource.getpagesize() / 1e9


def p95(values):
    v = sorted(values)
    return v[min(len(v) - 1, int(math.ceil(0.95 * (len(v) - 1))))] if v else math.nan


def _mean(values):
    values = [v for v in values if v is not None]
    return statistics.mean(values) if values else None


def _fmt(value, spec):
    return "n/a" if value is None else format(value, spec)


def table(records: list[dict]) -> str:
    """Markdown table per planner (see the module docstring)."""
    head = ("| planner | built-in | TPCAP | gear shifts | mean abs kappa [1/m] | max abs dkappa/ds [1/m^2] | "
            "pos. err. [m] | head. err. [deg] | time median / p95 [s] |")
    lines = [head, "|" + "---|" * 9]
    by = {}
    for r in records:
        by.setdefault(r["planner"], []).append(r)
    for name in [p for p in ORDER if p in by] + [p for p in by if p not in ORDER]:
        rs = by[name]
        bi = [r for r in rs if r["family"] != "tpcap"]
        tp = [r for r in rs if r["family"] == "tpcap"]
        ok = [r for r in rs if r["success"] and r["metrics"]]
        times = [r["timing"]["total"] for r in rs]

        def m(key, ok=ok):
            return _mean([r["metrics"][key] for r in ok])

        def succ(group):
            if not group:
                return "-"
            solved = sum(r["success"] for r in group)
            return f"{solved}/{len(group)} ({100.0 * solved / len(group):.1f} %)"

        lines.append(
            f"| {name} | {succ(bi)} | {succ(tp)} | {_fmt(m('gear_shifts'), '.3f')} | "
            f"{_fmt(m('mean_abs_curvature'), '.3f')} | "
            f"{_fmt(m('max_abs_dcurvature_ds'), '.3f')} | {_fmt(m('terminal_position_error'), '.1e')} | "
            f"{_fmt(m('terminal_heading_error_deg'), '.1e')} | {statistics.median(times):.2f} / {p95(times):.2f} |")
    statuses = {}
    for r in records:
        statuses.setdefault(r["planner"], {}).setdefault(r["status"], 0)
        statuses[r["planner"]][r["status"]] += 1
    loads = [r["load1"] for r in records if "load1" in r]
    over = [r["timing"]["total"] - r["timing"]["budget"] for r in records]
    lines.append("")
    if loads:
        lines.append(f"Load average (1 min) during the runs: median {statistics.median(loads):.2f}, "
                     f"max {max(loads):.2f}.")
    lines.append(f"Largest overrun of the budget: {max(over):+.2f} s.")
    lines.append("Statuses: " + "; ".join(f"{p}: " + ", ".join(f"{k} {v}" for k, v in sorted(s.items()))
                                         for p, s in statuses.items()))
    return "\n".join(lines)


def read_records(paths) -> list[dict]:
    out = []
    for path in paths:
        for line in Path(path).read_text(encoding="utf-8").splitlines():
            if line.strip():
                out.append(json.loads(line))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--planners", default=",".join(ORDER), help=f"comma-separated subset of {', '.join(PLANNERS)}")
    ap.add_argument("--suite", choices=("all", "builtin", "tpcap"), default="all")
    ap.add_argument("--limit", type=int, default=None, help="first N scenes of each suite")
    ap.add_argument("--budget", type=float, default=60.0, help="planning budget per run [s]")
    ap.add_argument("--out", default="baselines.jsonl", help="JSONL records (appended)")
    ap.add_argument("--resume", action="store_true", help="skip (planner, scene) pairs already in --out")
    ap.add_argument("--report", nargs="+", default=None, help="only print the table of these JSONL files")
    ap.add_argument("--max-rss-gb", type=float, default=8.0,
                    help="forget the cached NLPs when this process grows beyond this [GB] (they are rebuilt on use)")
    args = ap.parse_args(argv)
    if args.report:
        print(table(read_records(args.report)))
        return 0
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    unknown = sorted(set(planners) - set(PLANNERS))
    if unknown:
        ap.error(f"unknown planner(s) {unknown}; choose from {', '.join(PLANNERS)}")
    specs = scene_specs(args.suite, args.limit)
    out = Path(args.out)
    done = set()
    if args.resume and out.exists():
        done = {(r["planner"], r["scene"]) for r in read_records([out])}
    records = read_records([out]) if args.resume and out.exists() else []
    t_all = time.perf_counter()
    print(f"machine: {machine()}; load average {os.getloadavg()}", flush=True)
    with out.open("a" if args.resume else "w", encoding="utf-8") as fh:
        for name in planners:
            planner = make_planner(name)
            for family, spec in specs:
                scene = load_scene(spec)
                if (name, scene.name) in done:
                    continue
                res = planner.plan(scene, budget=args.budget)
                rec = record(name, family, scene, res)
                records.append(rec)
                fh.write(json.dumps(rec, allow_nan=False) + "\n")
                fh.flush()
                print(f"{name:12s} {scene.name:16s} {res.status:18s} {res.timing['total']:7.2f} s  "
                      f"{res.message[:90]}", flush=True)
                if current_rss_gb() > args.max_rss_gb:
                    clear_cache()
    print(f"\nall runs: {time.perf_counter() - t_all:.0f} s; budget {args.budget} s per run; records in {out}; "
          f"NLP cache {cache_info()}\n")
    print(table([r for r in records if r["planner"] in planners]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
