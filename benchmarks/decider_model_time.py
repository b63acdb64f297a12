"""Time the geometric decider's scene model (candidates, searches, escalation) under option variants.

``GeometricDecider(options).model(scene)`` is the part of a first proposal that the candidate
searches cost. This machine's speed drifts by tens of percent within minutes, so the variants are
run *interleaved* (A B A B ...) and each build reports wall and CPU time; compare pairs, not runs
minutes apart. Not a test: run by hand::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/decider_model_time.py l-corridor-03 \\
        --variant maneuver_target_cell=0 --variant maneuver_target_cell=0.5 --repeats 3

A variant is a comma-separated list of ``key=value`` (JSON values) overriding GeometricOptions;
an empty variant ("") is the defaults.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time


def parse_variant(text: str) -> dict:
    out = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        key, _, value = item.partition("=")
        out[key] = json.loads(value)
    return out


def main() -> None:
    from parkmind.decision.geometric import GeometricDecider
    from parkmind.io import load_scene

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", help="built-in scene name or scene file")
    ap.add_argument("--variant", action="append", default=[], help="key=value[,key=value] (repeatable)")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    variants = args.variant or [""]
    scene = load_scene(args.scene)
    walls: dict[str, list[float]] = {v: [] for v in variants}
    for r in range(args.repeats):
        for v in variants:
            decider = GeometricDecider(parse_variant(v))
            t, c = time.perf_counter(), time.process_time()
            model = decider.model(scene)
            wall, cpu = time.perf_counter() - t, time.process_time() - c
            walls[v].append(wall)
            print(f"run {r + 1} [{v or 'defaults'}]: wall {wall:.1f} s, cpu {cpu:.1f} s, "
                  f"escalated {model.escalated}, candidates {model.counts}", flush=True)
    print(f"\n{args.scene}: median over {args.repeats} interleaved runs")
    for v in variants:
        w = walls[v]
        print(f"  [{v or 'defaults'}] wall {statistics.median(w):.1f} s (min {min(w):.1f}, max {max(w):.1f})")


if __name__ == "__main__":
    main()
