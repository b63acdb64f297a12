"""Evolve the shipped knowledge base (src/parkmind/knowledge/data/shipped.json) again.

The shipped base was evolved from the empty base on the first 8 training scenes of each of the
8 training families (64 scenes; the certified training suite has 235), with the geometric
decider and reviser, 12 candidate deltas, 3 per failure, 2 workers (docs/knowledge.md §6)::

    python benchmarks/evolve_shipped.py --kb /tmp/shipped.json          # ~25-45 min on 2 cores
    python benchmarks/evolve_shipped.py --kb /tmp/shipped.json --resume # after Ctrl-C / kill -9

Extra arguments are passed to ``parkmind evolve`` unchanged; ``--per-family N`` changes the subset,
and ``--print-suite`` only prints it (Table II on the training suite, docs/knowledge.md §6)::

    parkmind bench --suite "$(python benchmarks/evolve_shipped.py --print-suite --per-family 4)" ...
"""

from __future__ import annotations

import argparse
import subprocess
import sys

from parkmind.scene.builtin.training import RANGES, training_names


def subset_suite(per_family: int) -> str:
    """The first ``per_family`` training scenes of every family, comma-joined (a suite spec)."""
    return ",".join(name for family in RANGES for name in training_names(family)[:per_family])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--per-family", type=int, default=8, help="training scenes per family (default 8)")
    parser.add_argument("--print-suite", action="store_true", help="print the suite spec and exit")
    args, rest = parser.parse_known_args()
    if args.print_suite:
        print(subset_suite(args.per_family))
        return 0
    defaults = {"--budget": "12", "--per-trigger": "3", "--workers": "2"}
    command = [sys.executable, "-m", "parkmind", "evolve", "--suite", subset_suite(args.per_family)]
    for flag, value in defaults.items():
        if flag not in rest:
            command += [flag, value]
    return subprocess.call(command + rest)


if __name__ == "__main__":
    sys.exit(main())
