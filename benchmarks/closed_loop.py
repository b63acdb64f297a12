"""Closed-loop execution of validated plans on the built-in suite (paper §IV, "Closed-loop success").

For every built-in scene: plan with the online loop and the geometric decider
(``run_online(scene, make_decider("geometric"))``, at most 3 attempts), and if the plan validated,
execute ``result.final.trajectory`` with ``parkmind.control.simulate`` (Stanley--PID at 0.05 s,
exact footprint checks). Prints one row per scene and the aggregate:

* planning success: validated plans / scenes;
* closed-loop success: ``plan validated and status == 'reached'`` (0.50 m, 10 deg of the goal),
  over all scenes (the paper's definition) and over the executed runs;
* collision rate: runs with an obstacle collision or a boundary violation / executed runs (runs
  that passed planning validation and entered execution), each run counted once;
* tracking errors over the executed runs: the median and the max over scenes of each run's max
  and RMS lateral error [m] and max and RMS heading error [deg].

``--disturb`` adds ``--seeds`` disturbed runs per executed plan: a Gaussian initial offset
(std ``--offset-std`` LON LAT DTHETA, default 0.1 m, 0.1 m, 0.03 rad) and a constant steering
bias of ``--steering-bias`` rad (default 0.02) whose sign alternates with the seed (+ for even
seeds), all drawn from ``Disturbances(seed=seed)``.

Not a test: run by hand (about 40 online plans, a few minutes on 2 cores)::

    .venv/bin/python benchmarks/closed_loop.py --out closed_loop.jsonl
    .venv/bin/python benchmarks/closed_loop.py --jobs 2 --disturb --seeds 3 --out closed_loop.jsonl
    .venv/bin/python benchmarks/closed_loop.py --scenes bay-reverse-01 parallel-03
    .venv/bin/python benchmarks/closed_loop.py --from closed_loop.jsonl      # table of a previous run
    .venv/bin/python benchmarks/closed_loop.py --results-dir runs/         # keep the plans, then e.g.
    parkmind simulate bay-reverse-01 runs/bay-reverse-01.json --gif bay.gif
    .venv/bin/python benchmarks/closed_loop.py --results-dir runs/ --replay --disturb   # same plans again

Output: one JSON line per run (``condition`` "nominal" or "disturbed", ``seed``; a scene whose
plan did not validate gives one "nominal" line with ``executed: false``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path


def run_scene(name: str, disturb: bool, seeds: int, offset_std: tuple, bias: float,
              results_dir: str | None = None, replay: bool = False) -> list[dict]:
    """Plan one built-in scene, execute the validated plan nominally (and disturbed); JSON records.
    With ``results_dir`` the online result JSON is also written there as ``<scene>.json`` (the
    input of ``parkmind simulate``); with ``replay`` it is read from there instead of planning."""
    from parkmind.decision.online import run_online
    from parkmind.decision.registry import make_decider
    from parkmind.io import read_result_json, result_plan_and_trajectory, write_result_json
    from parkmind.scene.builtin import builtin_scene

    scene = builtin_scene(name)
    t0 = time.perf_counter()
    if replay:
        data = read_result_json(Path(results_dir) / f"{scene.name}.json")
        reference = result_plan_and_trajectory(data, scene)[1] if data["success"] else None
        success, status, attempts = data["success"], data["status"], len(data.get("attempts", []))
    else:
        online = run_online(scene, make_decider("geometric"))
        if results_dir is not None:
            write_result_json(online.to_dict(scene), Path(results_dir) / f"{scene.name}.json")
        reference = online.final.trajectory if online.success else None
        success, status, attempts = online.success, online.status, len(online.attempts)
    base = {
        "scene": scene.name, "family": scene.family, "decider": "geometric", "planning_success": success,
        "planning_status": status, "attempts": attempts, "plan_time": time.perf_counter() - t0, "replay": replay,
    }
    if reference is None:
        return [dict(base, condition="nominal", seed=None, executed=False)]
    return execute(scene, reference, base, disturb, seeds, offset_std, bias)


def execute(scene, reference, base: dict, disturb: bool, seeds: int, offset_std: tuple, bias: float) -> list[dict]:
    """The nominal run and, with ``disturb``, ``seeds`` disturbed runs of one validated reference."""
    from parkmind.control import ControllerParams, Disturbances, simulate

    conditions = [("nominal", None, Disturbances())]
    if disturb:
        for seed in range(seeds):
            sign = 1.0 if seed % 2 == 0 else -1.0
            conditions.append(("disturbed", seed, Disturbances(initial_offset_std=offset_std,
                                                               steering_bias=sign * bias, seed=seed)))
    records = []
    for condition, seed, dist in conditions:
        t1 = time.perf_counter()
        sim = simulate(scene, reference, ControllerParams(), dist, plan_validated=True)
        records.append(dict(
            base, condition=condition, seed=seed, executed=True, disturbances=dist.to_dict(),
            sim_time=time.perf_counter() - t1, reference_duration=reference.duration,
            collision=None if sim.collision is None else sim.collision.to_dict(scene.origin),
            **sim.summary(),
        ))
    return records


def run_scene_safe(name: str, *args) -> list[dict]:
    """:func:`run_scene`, with an exception (a bug, or a tree being edited) recorded, not raised."""
    import traceback

    try:
        return run_scene(name, *args)
    except Exception as exc:  # noqa: BLE001 - one broken scene must not lose the whole run
        from parkmind.scene.builtin import family_of

        return [{"scene": name, "family": family_of(name), "decider": "geometric", "planning_success": False,
                 "planning_status": "error", "attempts": 0, "plan_time": 0.0, "condition": "nominal", "seed": None,
                 "executed": False, "error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc()}]


# -- reporting -----------------------------------------------------------------------------------
def _pct(k: int, n: int) -> str:
    return f"{k}/{n} = {100.0 * k / n:.1f} %" if n else f"{k}/0"


def _errors(runs: list[dict]) -> list[str]:
    lines = []
    for key, label, scale, unit in (("max_lateral_error", "max lateral", 100.0, "cm"),
                                    ("rms_lateral_error", "RMS lateral", 100.0, "cm"),
                                    ("max_heading_error_deg", "max heading", 1.0, "deg"),
                                    ("rms_heading_error_deg", "RMS heading", 1.0, "deg")):
        vals = [scale * r[key] for r in runs]
        if vals:
            lines.append(f"  {label:<12} median {statistics.median(vals):7.2f} {unit:<3}  max {max(vals):7.2f} {unit}")
    return lines


def aggregate(runs: list[dict], n_scenes: int, n_planned: int, label: str) -> list[str]:
    """Aggregate lines for the runs of one condition (several seeds per scene are pooled)."""
    executed = [r for r in runs if r.get("executed")]
    ok = sum(r["success"] for r in executed)
    coll = sum(r["collision"] is not None for r in executed)
    per_scene = len({r["scene"] for r in executed})
    lines = [f"{label}: {len(executed)} executed run(s) of {per_scene} validated plan(s)"]
    if label.startswith("nominal"):
        lines.append(f"  closed-loop success   {_pct(ok, n_scenes)} of all scenes, {_pct(ok, len(executed))} of executed")
    else:
        lines.append(f"  closed-loop success   {_pct(ok, len(executed))} of executed runs")
    lines.append(f"  collision/boundary    {_pct(coll, len(executed))} of executed runs")
    statuses: dict[str, int] = {}
    for r in executed:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    lines.append("  statuses              " + ", ".join(f"{k} {v}" for k, v in sorted(statuses.items())))
    lines += _errors(executed)
    return lines


def report(records: list[dict]) -> str:
    nominal = sorted((r for r in records if r["condition"] == "nominal"), key=lambda r: r["scene"])
    disturbed = [r for r in records if r["condition"] == "disturbed"]
    lines = [f"{'scene':<16} {'plan':<5} {'att':>3} {'closed loop':<12} {'final [m]':>9} {'[deg]':>6} "
             f"{'lat max':>8} {'rms [cm]':>8} {'head max':>8} {'rms [deg]':>9} {'run [s]':>7}"
             + ("  disturbed reached" if disturbed else "")]
    for r in nominal:
        head = f"{r['scene']:<16} {'ok' if r['planning_success'] else 'FAIL':<5} {r['attempts']:>3} "
        if not r["executed"]:
            lines.append(head + (f"{'-':<12}" if "error" not in r else f"ERROR {r['error'][:80]}"))
            continue
        row = (head + f"{r['status']:<12} {r['final_position_error']:>9.3f} {r['final_heading_error_deg']:>6.2f} "
               f"{100 * r['max_lateral_error']:>8.2f} {100 * r['rms_lateral_error']:>8.2f} "
               f"{r['max_heading_error_deg']:>8.2f} {r['rms_heading_error_deg']:>9.2f} {r['duration']:>7.1f}")
        if disturbed:
            mine = [d for d in disturbed if d["scene"] == r["scene"]]
            row += f"  {sum(d['success'] for d in mine)}/{len(mine)}"
        if r["collision"] is not None:
            c = r["collision"]
            what = f"obstacle {c['obstacle']}" if c["kind"] == "obstacle" else "boundary"
            row += f"  [{what} at {c['time']:.1f} s, depth {100 * (c['depth'] or 0.0):.1f} cm]"
        lines.append(row)
    n, planned = len(nominal), sum(r["planning_success"] for r in nominal)
    lines += ["", f"decider geometric, {n} built-in scene(s)", f"planning success      {_pct(planned, n)}"]
    errors = sum("error" in r for r in nominal)
    if errors:
        lines.append(f"  ({errors} scene(s) raised an exception, counted as planning failures)")
    lines += aggregate(nominal, n, planned, "nominal")
    if disturbed:
        std = disturbed[0]["disturbances"]["initial_offset_std"]
        bias = abs(disturbed[0]["disturbances"]["steering_bias"])
        lines += aggregate(disturbed, n, planned,
                           f"disturbed (offset std {std[0]:g} m, {std[1]:g} m, {std[2]:g} rad; steering bias +-{bias:g} rad)")
    return "\n".join(lines)


def main(argv=None) -> int:
    from parkmind.scene.builtin import builtin_names

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", nargs="*", help="built-in scene names (default: the whole suite)")
    ap.add_argument("--jobs", type=int, default=1, help="scenes planned in parallel processes")
    ap.add_argument("--disturb", action="store_true", help="also run disturbed executions")
    ap.add_argument("--seeds", type=int, default=3, help="disturbed runs per plan (with --disturb)")
    ap.add_argument("--offset-std", type=float, nargs=3, default=(0.1, 0.1, 0.03), metavar=("LON", "LAT", "DTHETA"))
    ap.add_argument("--steering-bias", type=float, default=0.02, help="[rad] magnitude; sign alternates by seed")
    ap.add_argument("--out", type=Path, help="write one JSON line per run here")
    ap.add_argument("--results-dir", type=Path, help="also write each online result JSON here (<scene>.json)")
    ap.add_argument("--replay", action="store_true",
                    help="do not plan: execute the results saved in --results-dir (controller changes only)")
    ap.add_argument("--from", dest="source", type=Path, help="only print the table of a previous --out file")
    args = ap.parse_args(argv)
    if args.source is not None:
        records = [json.loads(line) for line in args.source.read_text().splitlines() if line.strip()]
        print(report(records))
        return 0
    names = args.scenes or builtin_names()
    if args.replay and args.results_dir is None:
        ap.error("--replay needs --results-dir")
    job = (args.disturb, args.seeds, tuple(args.offset_std), args.steering_bias,
           None if args.results_dir is None else str(args.results_dir), args.replay)
    records: list[dict] = []
    sink = args.out.open("w") if args.out else None
    t0 = time.perf_counter()

    def collect(recs: list[dict]) -> None:
        records.extend(recs)
        r = recs[0]
        state = r["status"] if r["executed"] else r.get("error", "-")
        print(f"{r['scene']:<16} plan {'ok' if r['planning_success'] else 'FAIL'} ({r['plan_time']:.1f} s) "
              f"closed loop {state}", file=sys.stderr, flush=True)
        if sink:
            for rec in recs:
                sink.write(json.dumps(rec) + "\n")
            sink.flush()

    try:
        if args.jobs > 1:
            with ProcessPoolExecutor(args.jobs) as pool:
                for f in as_completed([pool.submit(run_scene_safe, n, *job) for n in names]):
                    collect(f.result())
        else:
            for n in names:
                collect(run_scene_safe(n, *job))
    finally:
        if sink:
            sink.close()
    print(report(records))
    print(f"total wall time {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
