"""Speed and reliability of ``solve_segment`` on feasible segments of the built-in suite.

Segments are sampled so that a collision-free single-gear motion is known to exist:

* intermediate: from the scene's start (at rest), drive a random two-arc path (random gear,
  steering within limits, 2.5-9 m) whose sampled sweep keeps >= 0.06 m clearance (d_safe = 0.05 m
  must be achievable); its end is the anchor,
  grounded with Algorithm 1 (``parkmind.ocp.grounding.ground_plan``, default parameters);
* final: from the goal, drive such a random two-arc path away in one gear; its end is
  the staging pose and the segment drives back to the exact goal in the opposite gear.

Times are wall-clock on this machine; "solve" is the NLP solver only, "wall" the whole
``solve_segment`` call, "wall - build" excludes building NLP structures (first use of an
(N, P, V) structure; cached afterwards). Not a test: run by hand.

Usage::

    .venv/bin/python benchmarks/ocp_speed.py [--per-scene 4] [--scenes bay-reverse-01 ...] [--seed 0] [--tight]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time

import numpy as np

from parkmind.geometry.clearance import clearances
from parkmind.geometry.cspace import in_cfree_many
from parkmind.ocp import Ipopt, solve_segment
from parkmind.ocp.grounding import ground_plan
from parkmind.ocp.model import simulate
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene import Pose
from parkmind.scene.builtin import builtin_names, builtin_scene
from parkmind.validation import validate

SPEED = 1.0  # [m/s] of the sampling walk
DT = 0.05  # [s]
TIGHT = (0.06, 0.25)  # [m] sampled sweeps keep >= TIGHT[0]; with --tight they also come within TIGHT[1]


def random_walk(scene, pose, gear: int, rng, tight: bool = False) -> np.ndarray | None:
    """Poses of a random two-arc single-gear path from ``pose`` if its sampled sweep keeps at least
    TIGHT[0] clearance (with ``tight``: and comes within TIGHT[1] of the environment)."""
    veh = scene.vehicle
    length = rng.uniform(2.5, 9.0)
    split = rng.uniform(0.3, 0.7)
    deltas = rng.uniform(-veh.max_steer, veh.max_steer, size=2) * rng.choice([0.0, 0.5, 1.0], size=2)
    steps = int(length / (SPEED * DT))
    controls = np.zeros((steps, 2))
    x0 = np.array([*pose, gear * SPEED, deltas[0]])
    xs = simulate(x0, controls[: int(split * steps)], DT, veh.wheelbase)
    x1 = xs[-1].copy()
    x1[4] = deltas[1]
    xs = np.vstack([xs, simulate(x1, controls[int(split * steps) :], DT, veh.wheelbase)[1:]])
    poses = xs[:, :3]
    if not np.all(in_cfree_many(scene, poses)):
        return None
    c = float(np.min(clearances(scene, poses)))
    if c < TIGHT[0] or (tight and c > TIGHT[1]):  # the OCP needs d_safe = 0.05 m all along
        return None
    return poses


def sample_segments(scene, rng, count: int, tries: int = 300, tight: bool = False):
    """``count`` (kind, x_init, GroundedSegment) with a known collision-free single-gear motion."""
    out = []
    start = scene.start.as_array()
    goal = scene.goal.as_array()
    for _ in range(tries):
        if len(out) >= count:
            break
        final = len(out) % 2 == 1
        gear = int(rng.choice([1, -1]))
        walk = random_walk(scene, goal if final else start, gear, rng, tight)
        if walk is None or math.hypot(*(walk[-1, :2] - walk[0, :2])) < 2.0:
            continue
        if final:
            x_init = np.array([*walk[-1], 0.0, 0.0])
            mode = "forward" if gear < 0 else "reverse"  # drive back along the walk
            plan = ManeuverPlan((PlanSegment(scene.goal, mode, "benchmark"),))
            seg = ground_plan(plan, scene)[0]
        else:
            x_init = np.array([*start, 0.0, 0.0])
            mode = "forward" if gear > 0 else "reverse"
            anchor = Pose(*walk[-1])
            plan = ManeuverPlan((PlanSegment(anchor, mode, "benchmark"), PlanSegment(scene.goal, "forward", "")))
            seg = ground_plan(plan, scene)[0]
        out.append(("final" if final else "intermediate", x_init, seg))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-scene", type=int, default=4)
    ap.add_argument("--scenes", nargs="*", default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--verbose", action="store_true")
    ap.add_argument("--tight", action="store_true", help=f"only segments passing {TIGHT} m from obstacles")
    ap.add_argument("--mu-strategy", default="adaptive", help="IPOPT barrier strategy (adaptive | monotone)")
    ap.add_argument("--dump", default=None, help="write the failed segments (scene, x_init, grounded segment) here")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    names = args.scenes or builtin_names()
    rows, failed = [], []
    for name in names:
        scene = builtin_scene(name)
        for kind, x_init, seg in sample_segments(scene, rng, args.per_scene, tight=args.tight):
            t0 = time.perf_counter()
            res = solve_segment(scene, x_init, seg, solver=Ipopt(mu_strategy=args.mu_strategy))
            wall = time.perf_counter() - t0
            build = sum(t.build_time for t in res.diagnostics.tries)
            valid = None
            if res.success:  # the independent validator (exact sweep) on this segment alone
                tr = res.trajectory
                sub = dataclasses.replace(scene, start=Pose(*x_init[:3]), goal=Pose(tr.x[-1], tr.y[-1], tr.theta[-1]))
                report = validate(sub, tr, (seg,))
                valid = report.ok
                if not report.ok:
                    print(f"{name}: solved but not validated: {report.summary()}")
            knot_min = float("nan")
            start_clear = float(clearances(scene, x_init[None, :3])[0])
            if res.success and start_clear >= 0.05:  # a start closer than d_safe ramps the margin up
                knot_min = float(np.min(clearances(scene, res.trajectory.poses[1:])))
            rows.append(dict(scene=name, kind=kind, mode=seg.mode, status=res.status, wall=wall, build=build,
                             solve=res.solve_time, iters=res.iterations, tries=len(res.diagnostics.tries),
                             N=res.diagnostics.tries[-1].N if res.diagnostics.tries else 0,
                             pieces=res.diagnostics.tries[-1].pieces if res.diagnostics.tries else 0,
                             knot_min=knot_min, valid=valid))
            r = rows[-1]
            if not res.success:
                failed.append({"scene": name, "x_init": x_init.tolist(), "segment": {
                    "index": seg.index, "anchor": seg.anchor.as_list(), "mode": seg.mode, "rho": seg.rho,
                    "radius": seg.radius, "heading_tol": seg.heading_tol, "w_pos": seg.w_pos, "w_theta": seg.w_theta,
                    "is_final": seg.is_final}, "summary": res.diagnostics.summary})
            if args.verbose or not res.success:
                print(f"{name:16s} {kind:12s} {seg.mode:8s} {r['status']:24s} wall {wall:6.3f} s  build {build:5.2f} s  "
                      f"solve {r['solve']:6.3f} s  it {r['iters']:4d}  tries {r['tries']}  N {r['N']}  pieces {r['pieces']}")
    if args.dump:
        with open(args.dump, "w") as fh:
            json.dump(failed, fh, indent=1)
    if not rows:
        print("no segments sampled")
        return
    ok = [r for r in rows if r["status"] == "solved"]
    arr = lambda key, sel=rows: np.array([r[key] for r in sel], dtype=float)  # noqa: E731
    print(f"\n{len(rows)} segments on {len(names)} scenes: {len(ok)} solved ({100 * len(ok) / len(rows):.1f} %)")
    statuses = {}
    for r in rows:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    print("statuses:", statuses)
    for label, sel in (("all", rows), ("solved", ok)):
        if not sel:
            continue
        w, b, s, it = arr("wall", sel), arr("build", sel), arr("solve", sel), arr("iters", sel)
        q = lambda v: f"median {np.median(v):.3f}  p90 {np.percentile(v, 90):.3f}  max {np.max(v):.3f}"  # noqa: E731
        print(f"[{label}] wall          {q(w)} s")
        print(f"[{label}] wall - build  {q(w - b)} s")
        print(f"[{label}] solver        {q(s)} s")
        print(f"[{label}] iterations    median {np.median(it):.0f}  p90 {np.percentile(it, 90):.0f}  max {np.max(it):.0f}")
    if ok:
        km = arr("knot_min", ok)
        km = km[np.isfinite(km)]
        active = int(np.sum(km < 0.06))
        print(f"[solved] min knot clearance per segment (starts >= d_safe from everything, {len(km)} segments): "
              f"min {np.min(km):.4f} m, median {np.median(km):.4f} m; {active} segments with an active "
              f"clearance constraint (< 0.06 m; d_safe = 0.05 m)")
        print(f"[solved] tries: {np.bincount(arr('tries', ok).astype(int)).tolist()} (index = number of tries)")
        n_valid = sum(bool(r["valid"]) for r in ok)
        print(f"[solved] independently validated (parkmind.validation, exact sweep): {n_valid} / {len(ok)}")
    print(f"NLP builds: {sum(r['build'] for r in rows):.1f} s in total")


if __name__ == "__main__":
    main()
