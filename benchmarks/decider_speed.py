"""CPU time and decisions of the geometric decider's first proposal, old vs new code, interleaved.

Per scene, a fresh interpreter per code version (``--old DIR``: a ``git worktree`` of the commit
before, run with ``PYTHONPATH=DIR/src``) builds the decider with the shipped knowledge and makes
the first proposal (no OCP); CPU is ``time.process_time`` of the proposal. The plan (modes and
anchors, printed to 1e-9) must be identical: the speed-ups of issue 18 change no decision.
Exit code 1 if any plan differs. Not a test: run by hand, e.g.

    .venv/bin/python benchmarks/decider_speed.py --old /tmp/pm-old --scenes bay-reverse-01,parallel-01
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
DEFAULT = "bay-reverse-01,parallel-01,garage-01,angled-01,l-corridor-01,dead-end-01,aisle-exit-01,clutter-01"


def child(spec: str) -> dict:
    from parkmind.decision.base import DecisionContext
    from parkmind.decision.registry import make_decider
    from parkmind.io import load_scene
    from parkmind.knowledge.store import resolve_knowledge

    scene = load_scene(spec)
    entries = resolve_knowledge("shipped").retrieve(scene)
    decider = make_decider("geometric")
    t0 = time.process_time()
    proposal = decider.propose(scene, DecisionContext(attempt=0, max_attempts=3, knowledge=entries))
    cpu = time.process_time() - t0
    plan = None if proposal.plan is None else [
        (s.mode, f"{s.anchor.x:.9f} {s.anchor.y:.9f} {s.anchor.theta:.9f}") for s in proposal.plan.segments]
    searches = [n for n in proposal.notes if n.startswith("search ")]  # status: a wall-clock cap can end a search
    return {"cpu": cpu, "plan": plan, "error": proposal.error, "searches": searches}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, required=True)
    ap.add_argument("--scenes", default=DEFAULT)
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(args.child)))
        return
    versions = {"new": SRC, "old": args.old.resolve() / "src"}
    rows, differ = [], []
    for k, name in enumerate(s.strip() for s in args.scenes.split(",") if s.strip()):
        out = {}
        for version in (list(versions) if k % 2 == 0 else list(versions)[::-1]):
            env = dict(os.environ, PYTHONPATH=str(versions[version]))
            done = subprocess.run([sys.executable, __file__, "--old", str(args.old), "--child", name], env=env,
                                  capture_output=True, text=True, check=True)
            out[version] = json.loads(done.stdout.strip().splitlines()[-1])
        same = out["new"]["plan"] == out["old"]["plan"]
        if not same:
            differ.append(name)
            for version in versions:
                print(f"  {version}: {out[version]['plan']}\n    " + "\n    ".join(out[version]["searches"]))
        rows.append((name, out["old"]["cpu"], out["new"]["cpu"], same))
        print(f"{name:16s} old {out['old']['cpu']:6.2f} s  new {out['new']['cpu']:6.2f} s  "
              f"{out['new']['cpu'] / out['old']['cpu']:.2f}x  {'same plan' if same else 'PLAN DIFFERS'}", flush=True)
    old, new = sum(r[1] for r in rows), sum(r[2] for r in rows)
    print(f"\nall {len(rows)} scenes: old {old:.2f} s, new {new:.2f} s CPU ({new / old:.2f}x); "
          f"plans identical: {len(rows) - len(differ)}/{len(rows)}" + (f" (differ: {', '.join(differ)})" if differ else ""))
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
