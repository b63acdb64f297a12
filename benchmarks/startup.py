"""Start-up cost of the ``parkmind`` command: wall and CPU time of short invocations, repeated
(hyperfine-like), optionally interleaved with an older checkout so machine drift cancels.

Each run is a fresh ``python -c 'from parkmind.cli.main import app; app()' ARGS`` (what the
console script does); CPU time is the child's user+system time from ``resource.getrusage``.
``--old DIR`` also runs the same commands with ``PYTHONPATH=DIR/src`` (e.g. a ``git worktree``
of the commit before), alternating old/new run by run. ``--importtime`` prints the slowest
imports of ``parkmind --help`` (``python -X importtime``). Not a test: run by hand, e.g.

    git worktree add /tmp/pm-old <commit>
    .venv/bin/python benchmarks/startup.py --old /tmp/pm-old --repeat 10 --importtime
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
COMMANDS = (("--help",), ("plan", "--help"), ("scenes", "list"), ("--version",))
ENTRY = "import sys; from parkmind.cli.main import app; sys.argv[0] = 'parkmind'; app()"


def run_once(src: Path, argv: tuple[str, ...]) -> tuple[float, float]:
    """(wall, cpu) seconds of one ``parkmind ARGV`` with ``PYTHONPATH=src``."""
    env = dict(os.environ, PYTHONPATH=str(src))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", ENTRY, *argv], env=env, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def slowest_imports(src: Path, argv: tuple[str, ...], top: int) -> list[tuple[int, str]]:
    """The ``top`` largest cumulative import times [us] of ``parkmind ARGV``."""
    env = dict(os.environ, PYTHONPATH=str(src))
    done = subprocess.run([sys.executable, "-X", "importtime", "-c", ENTRY, *argv], env=env,
                          capture_output=True, text=True, check=False)
    rows = []
    for line in done.stderr.splitlines():
        if line.startswith("import time:") and "|" in line and "cumulative" not in line:
            _, cumulative, name = line.split("|")
            rows.append((int(cumulative), name.rstrip()))
    return sorted(rows, reverse=True)[:top]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, help="checkout (git worktree) of the old code, run interleaved")
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--importtime", action="store_true", help="also list the slowest imports of --help")
    args = ap.parse_args()
    versions = {"new": SRC} | ({"old": args.old.resolve() / "src"} if args.old else {})
    samples = {(v, c): [] for v in versions for c in COMMANDS}
    for _ in range(args.repeat):
        for command in COMMANDS:
            for version, src in versions.items():
                samples[version, command].append(run_once(src, command))
    print(f"{args.repeat} runs each, interleaved; median (min) seconds; CPU = user+system of the child\n")
    print("| command | code | wall median | wall min | CPU median |")
    print("| --- | --- | --- | --- | --- |")
    for command in COMMANDS:
        for version in versions:
            walls, cpus = zip(*samples[version, command])
            print(f"| parkmind {' '.join(command)} | {version} | {statistics.median(walls):.3f} | {min(walls):.3f} | "
                  f"{statistics.median(cpus):.3f} |")
    if args.importtime:
        for version, src in versions.items():
            print(f"\nslowest imports of `parkmind --help` ({version}, cumulative ms):")
            for micros, name in slowest_imports(src, ("--help",), 12):
                print(f"  {micros / 1000:8.1f}  {name}")


if __name__ == "__main__":
    main()
