"""Closed-loop simulation of very long references (issue 19): CPU time of ``simulate`` on a
200 000-knot reference (the readers' cap), for two shapes:

* ``resampled``: the ``bay-reverse-01`` trajectory of a solved plan, resampled to 200 000 knots;
* ``wiggle``: 200 000 knots of sub-millimetre forward/reverse steps at standstill (66 666 gear
  segments: the worst case for the gear-segment merge, and a run that ends at the simulated-time cap).

    .venv/bin/python benchmarks/simulate_long.py [--knots 200000]

Prints status, knots of the executed run, simulated time limit and CPU time (time.process_time)
per case. Not a test: numbers depend on the machine.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from parkmind.control import simulate
from parkmind.control.reference import gear_segments
from parkmind.io import load_scene
from parkmind.plan.schema import parse_plan
from parkmind.trajectory import Trajectory

PLAN = {"segments": [
    {"anchor": [6.0, 3.5, 0.5], "mode": "forward", "rationale": "pull past the bay"},
    {"anchor": [0.0, -3.8, 1.5707963267948966], "mode": "reverse", "rationale": "reverse into the bay"}]}


def resampled(scene, knots: int) -> Trajectory:
    from parkmind.ocp.sequential import solve_plan

    result = solve_plan(scene, parse_plan(PLAN, scene))
    tr = result.trajectory
    t = np.linspace(tr.t[0], tr.t[-1], knots)
    cols = {name: np.interp(t, tr.t, getattr(tr, name)) for name in ("x", "y", "theta", "v", "delta", "a", "steer_rate")}
    return Trajectory(t=t, **cols)


def wiggle(scene, knots: int) -> Trajectory:
    steps = np.where(np.arange(knots - 1) % 3 == 2, -4e-4, 6e-4)
    x = scene.start.x + np.concatenate([[0.0], np.cumsum(steps)])
    z = np.zeros(knots)
    return Trajectory(t=0.01 * np.arange(knots), x=x, y=np.full(knots, scene.start.y),
                      theta=np.full(knots, scene.start.theta), v=z, delta=z, a=z, steer_rate=z)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--knots", type=int, default=200_000)
    args = ap.parse_args()
    scene = load_scene("bay-reverse-01")
    for name, make in (("resampled", resampled), ("wiggle", wiggle)):
        ref = make(scene, args.knots)
        c0 = time.process_time()
        segments = gear_segments(ref, split_at_stops=True)
        c1 = time.process_time()
        sim = simulate(scene, ref, plan_validated=False)
        c2 = time.process_time()
        print(f"{name:9s} knots {len(ref)}: gear segments {len(segments)} in {c1 - c0:.2f} s CPU; simulate "
              f"{sim.status}, {len(sim.t)} knots, limit {sim.time_limit:.0f} s simulated, {c2 - c1:.2f} s CPU")


if __name__ == "__main__":
    main()
