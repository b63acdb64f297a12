"""Soak benchmark (issue 19): generated scenes, plan files and result files through the CLI with
small budgets; counts crashes (a traceback or an exit code other than 0/1/2), budget overruns
(planning time in the result JSON beyond budget + 1 s) and wall time.

    .venv/bin/python benchmarks/soak.py --cases 300 --budget 3 --seed 0

Runs the CLI in this process (typer's CliRunner: the same code path as the console script, no
interpreter start-up per case). Cases: ``plan`` on a perturbed built-in scene (random shifts,
headings, extra obstacles, hostile numbers), ``solve`` with a generated plan file (valid,
malformed, duplicate keys, deep nesting), ``validate`` / ``simulate`` with a result file
(valid, tampered, strings in arrays, truncated). Not a test: numbers depend on the machine.
"""

from __future__ import annotations

import argparse
import json
import math
import random
import tempfile
import time
from pathlib import Path

from typer.testing import CliRunner

from parkmind.cli.main import app
from parkmind.io import load_scene
from parkmind.io.scene_json import scene_to_dict

SCENES = ("bay-reverse-01", "parallel-01", "angled-01", "dead-end-01", "garage-01")
GOOD_PLAN = {"segments": [
    {"anchor": [6.0, 3.5, 0.5], "mode": "forward", "rationale": "pull past the bay"},
    {"anchor": [0.0, -3.8, 1.5707963267948966], "mode": "reverse", "rationale": "reverse into the bay"}]}
HOSTILE = [1e308, -1e308, 1e-300, 0.0, 1e9, -7.5, 3.0]


def scene_case(rng: random.Random, folder: Path, k: int) -> Path:
    data = json.loads(json.dumps(scene_to_dict(load_scene(rng.choice(SCENES)))))
    kind = rng.randrange(5)
    if kind == 1:  # hostile heading or coordinate
        field = rng.choice(["start", "goal"])
        data[field][rng.randrange(3)] = rng.choice(HOSTILE)
    elif kind == 2:  # an extra obstacle, maybe huge in vertices
        n = rng.choice([3, 50, 2000, 6000])
        cx, cy = data["goal"][0] + rng.uniform(-8, 8), data["goal"][1] + rng.uniform(-8, 8)
        data["obstacles"].append([[cx + 0.5 * math.cos(2 * math.pi * i / n), cy + 0.5 * math.sin(2 * math.pi * i / n)]
                                  for i in range(n)])
    elif kind == 3:  # vehicle sanity
        data["vehicle"] = {"length": 4.5, "width": 1.85, "wheelbase": rng.choice([2.7, 10.0, 1e-300]),
                           "rear_overhang": 0.9, "min_turning_radius": rng.choice([5.0, 1e-9])}
    elif kind == 4:  # shifted far away
        dx, dy = rng.uniform(-1e6, 1e6), rng.uniform(-1e6, 1e6)
        data["workspace"] = [[x + dx, y + dy] for x, y in data["workspace"]]
        data["obstacles"] = [[[x + dx, y + dy] for x, y in o] for o in data["obstacles"]]
        for f in ("start", "goal"):
            data[f] = [data[f][0] + dx, data[f][1] + dy, data[f][2]]
    path = folder / f"scene-{k}.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def plan_case(rng: random.Random, folder: Path, k: int) -> Path:
    kind = rng.randrange(4)
    text = json.dumps(GOOD_PLAN)
    if kind == 1:
        text = text[:-1] + ', "segments": []}'
    elif kind == 2:
        text = "[" * rng.choice([70, 100_000])
    elif kind == 3:
        text = text.replace("0.5", rng.choice(["NaN", "1e400", '"0.5"']), 1)
    path = folder / f"plan-{k}.json"
    path.write_text(text, encoding="utf-8")
    return path


def tamper(rng: random.Random, result: Path, folder: Path, k: int) -> Path:
    data = json.loads(result.read_text())
    kind = rng.randrange(4)
    if kind == 1 and data.get("trajectory"):
        ys = data["trajectory"]["y"]
        ys[len(ys) // 2] -= 3.0
    elif kind == 2 and data.get("trajectory"):
        data["trajectory"]["x"][0] = "1.0"
    text = json.dumps(data)
    if kind == 3:
        text = text[: rng.randrange(len(text))]
    path = folder / f"result-{k}.json"
    path.write_text(text, encoding="utf-8")
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=300)
    ap.add_argument("--budget", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    runner = CliRunner()
    crashes, overruns, codes = [], [], {}
    t_start, cpu_start = time.perf_counter(), time.process_time()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        base, good = folder / "base.json", folder / "good-plan.json"
        good.write_text(json.dumps(GOOD_PLAN), encoding="utf-8")
        runner.invoke(app, ["solve", "bay-reverse-01", str(good), "--out", str(base)])
        for k in range(args.cases):
            kind = k % 3
            out = folder / f"out-{k}.json"
            if kind == 0:
                cmd = ["plan", str(scene_case(rng, folder, k)), "--budget", str(args.budget), "--out", str(out)]
            elif kind == 1:
                cmd = ["solve", "bay-reverse-01", str(plan_case(rng, folder, k)), "--out", str(out)]
            else:
                cmd = [rng.choice(["validate", "simulate"]), "bay-reverse-01", str(tamper(rng, base, folder, k))]
            res = runner.invoke(app, cmd)
            code = res.exit_code
            codes[code] = codes.get(code, 0) + 1
            crashed = code not in (0, 1, 2) or (res.exception is not None and not isinstance(res.exception, SystemExit))
            if crashed:
                crashes.append((cmd, code, repr(res.exception)))
            if kind == 0 and out.exists():
                result = json.loads(out.read_text())
                timing = result.get("timing", {})
                if timing.get("total", 0.0) > args.budget + 1.0:  # where the time went: decide / solve / feedback
                    attempts = [(a.get("status"), a.get("timing"), (a.get("proposal_error") or a.get("error") or "")[:80])
                                for a in result.get("attempts", [])]
                    overruns.append((cmd[1], result.get("status"), timing, attempts))
    wall, cpu = time.perf_counter() - t_start, time.process_time() - cpu_start
    print(f"cases {args.cases} (plan {len(range(0, args.cases, 3))}, budget {args.budget} s), exit codes {codes}")
    print(f"crashes {len(crashes)}, budget overruns > 1 s {len(overruns)}, wall {wall:.0f} s, CPU {cpu:.0f} s")
    for c in crashes[:10]:
        print("CRASH", c)
    for o in overruns[:10]:
        print("OVERRUN", o)


if __name__ == "__main__":
    main()
