"""Table II of a benchmark folder, split by where the scenes came from.

``parkmind bench`` writes one Table II over the whole suite. The knowledge measurement
(docs/knowledge.md §6) reports the training suite, the built-in suite and TPCAP separately;
this script prints one Table II per source from the folder's records, with the same rows and
statistics (``parkmind.bench.tables.table2``), plus the scenes whose outcome differs between the
full method and each variant::

    python benchmarks/table2_by_source.py runs/table2 [more folders]

Source of a record: ``tpcap`` (a ``.csv`` scene file), ``train`` (``train-*`` names), ``builtin``
(other built-in names), ``file`` (other scene files).
"""

from __future__ import annotations

import sys
from collections import defaultdict
from pathlib import Path

from parkmind.bench.records import read_records
from parkmind.bench.tables import TABLE2_COLUMNS, ablation_label, markdown_table, table2, table2_cells, validated


def source(record: dict) -> str:
    spec = str((record.get("scene") or {}).get("spec", ""))
    name = str((record.get("scene") or {}).get("name", ""))
    if spec.lower().endswith(".csv"):
        return "tpcap"
    if name.startswith("train-"):
        return "train"
    return "file" if spec.lower().endswith(".json") else "builtin"


def differences(records: list[dict]) -> list[str]:
    """``variant: scene full->variant`` for every scene whose planning outcome differs."""
    outcome = defaultdict(dict)
    for rec in records:
        outcome[rec["scene_id"]][ablation_label(rec)] = "ok" if validated(rec) else (
            (rec.get("planning") or {}).get("status") or rec.get("outcome"))
    lines = []
    for scene, by_label in sorted(outcome.items()):
        full = by_label.get("Full method")
        for label, value in sorted(by_label.items()):
            if label != "Full method" and value != full:
                lines.append(f"{label}: {scene} (full method {full}, variant {value})")
    return lines


def main(folders: list[str]) -> int:
    if not folders:
        print(__doc__)
        return 2
    groups: dict[str, list[dict]] = defaultdict(list)
    for folder in folders:
        for rec in read_records(Path(folder) / "records.jsonl").records:
            groups[source(rec)].append(rec)
    for name, records in sorted(groups.items()):
        scenes = len({r["scene_id"] for r in records})
        print(f"## {name}: {scenes} scenes, {len(records)} runs\n")
        print(markdown_table(TABLE2_COLUMNS, [table2_cells(s) for s in table2(records)]))
        diff = differences(records)
        print("\nOutcome differences:" if diff else "\nOutcome differences: none")
        for line in diff:
            print(f"* {line}")
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
