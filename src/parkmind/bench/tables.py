"""Tables I and II of the paper from benchmark records, conditioned exactly as §IV defines it.

For one method (planner, with its decider for SE-LLM-OCP) over a set of runs:

* **Planning succ. (%)** = runs whose trajectory passed the common validator / all runs;
* **gear shifts, mean |kappa|, max |dkappa/ds|** = means over the *validated* runs of the
  per-trajectory metrics of :mod:`parkmind.validation.metrics` (``max |dkappa/ds|`` is the mean of
  each trajectory's maximum, as in the paper);
* **Pos. err. (m), Orie. err. (deg)** = means over the validated runs of the planned trajectory's
  final pose error to the goal (not the executed one); "n/a" when no validated run has one
  (Hybrid A*: no continuous terminal pose, as the paper's "---");
* **Closed-loop succ. (%)** = runs that were validated and then executed to within 0.50 m and
  10 deg of the goal without collision or boundary violation / all runs;
* **Coll. (%)** = runs whose execution hit an obstacle or left the workspace (counted once per
  run) / runs that entered execution (validated runs; planning failures are excluded, failed
  executions included).

Runs that crashed (an exception, see :mod:`parkmind.bench.tasks`) count as runs, as planning
failures unless their planning had finished, and never as executed. The closed-loop columns
are "n/a" when the benchmark ran without ``--simulate``. Stochastic methods contribute all their
runs (three per scene by default), with no best-run selection.

Table I compares the planners (full methods only); the records of the ablation variants of
SE-LLM-OCP (``record["ablation"]``, see :data:`parkmind.bench.tasks.ABLATIONS`) enter only
Table II: one row per variant with the paper's label, in the paper's order, then "Full method"
(the same SE-LLM-OCP records as in Table I), with planning succ., CL succ. and coll., the same
:class:`MethodStats` and conditioning as Table I.

:func:`write_tables` writes ``table1.md`` (Table I over all scenes, per-family breakdowns,
statuses and cost) and ``table1.csv`` (one row per method and group, group ``all`` or a family,
full precision, counts included); :func:`write_table2` writes ``table2.md`` and ``table2.csv``
when the records hold ablation variants.
"""

from __future__ import annotations

import csv
import io
import math
import statistics
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Iterable

from parkmind.bench.tasks import ABLATIONS, DECIDER_PLANNERS
from parkmind.redact import redact_text

# planner -> (label, position) in the paper's row order
LABELS = {
    "hybrid-astar": ("HA*", 0),
    "direct-ocp": ("Direct OCP", 1),
    "ha-ocp": ("HA*+OCP", 2),
    "smc-ocp": ("SMC-OCP", 3),
    "se-llm-ocp": ("SE-LLM-OCP", 4),
}
#: the paper's Table I (its own benchmark of 38 scenes, an LLM decider), for reference only
PAPER_TABLE1 = {
    "HA*": (92.1, 2.571, 0.158, 4.000, None, None, 55.3, 40.0),
    "Direct OCP": (52.6, 2.500, 0.151, 3.702, 0.003, 0.068, 47.4, 10.0),
    "HA*+OCP": (76.3, 2.138, 0.158, 3.556, 0.028, 0.529, 63.2, 17.2),
    "SMC-OCP": (60.5, 2.261, 0.162, 3.776, 0.029, 0.482, 47.4, 21.7),
    "SE-LLM-OCP": (94.7, 1.593, 0.116, 2.437, 0.006, 0.112, 84.2, 11.1),
}
#: the paper's Table II (same benchmark), for reference only: planning succ., CL succ., coll. (%)
PAPER_TABLE2 = {
    "w/o evolved knowledge": (85.1, 74.6, 12.4),
    "w/o failure feedback": (79.8, 68.4, 13.2),
    "w/o soft constraints": (83.3, 76.3, 8.4),
    "Full method": (94.7, 84.2, 11.1),
}
FULL_METHOD = "Full method"
TABLE2_COLUMNS = ("Configuration", "Runs", "Planning succ. (%)", "CL succ. (%)", "Coll. (%)")
COLUMNS = ("Method", "Runs", "Succ. (%)", "Gear shifts", "Mean |κ| (1/m)", "Max |dκ/ds| (1/m²)",
           "Pos. err. (m)", "Orie. err. (deg)", "CL succ. (%)", "Coll. (%)")
NA = "n/a"


@dataclass(frozen=True)
class MethodStats:
    """Table I quantities of one method over one group of runs (None = not applicable)."""

    method: str
    label: str
    group: str
    runs: int
    scenes: int
    crashed: int
    validated: int
    planning_success_pct: float | None
    gear_shifts: float | None
    mean_abs_curvature: float | None
    max_abs_dcurvature_ds: float | None
    terminal_position_error: float | None
    terminal_heading_error_deg: float | None
    simulated: bool
    executed: int
    closed_loop_success: int
    closed_loop_success_pct: float | None
    collisions: int
    collision_pct: float | None
    wall_time_median: float | None
    wall_time_p95: float | None
    cpu_time_median: float | None
    peak_rss_mb_median: float | None
    peak_rss_mb_max: float | None
    in_place_rotation_deg: float | None = None  # robots: heading change while not translating (mean over validated runs)


def method_label(method: str) -> str:
    """``se-llm-ocp[geometric]`` -> ``SE-LLM-OCP (geometric)``, ``se-llm-ocp[geometric,no-feedback]``
    -> ``SE-LLM-OCP (geometric, w/o failure feedback)``; unknown planners keep their name."""
    planner, _, rest = method.partition("[")
    label = LABELS.get(planner, (planner, 0))[0]
    if not rest:
        return label
    return f"{label} ({', '.join(ABLATIONS.get(part, part) for part in rest.rstrip(']').split(','))})"


def method_order(method: str) -> tuple:
    planner = method.partition("[")[0]
    return (LABELS.get(planner, ("", len(LABELS)))[1], method)


def _mean(values: Iterable) -> float | None:
    vals = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    return statistics.fmean(vals) if vals else None


def _median(values: Iterable) -> float | None:
    vals = [v for v in values if v is not None]
    return statistics.median(vals) if vals else None


def _quantile(values: list[float], q: float) -> float | None:
    vals = sorted(v for v in values if v is not None)
    if not vals:
        return None
    return vals[min(len(vals) - 1, max(0, math.ceil(q * len(vals)) - 1))]


def _pct(num: int, den: int) -> float | None:
    return 100.0 * num / den if den else None


def validated(rec: dict) -> bool:
    return bool((rec.get("planning") or {}).get("success"))


def executed(rec: dict) -> bool:
    """Entered execution: a validated run that the closed loop ran to its end."""
    return validated(rec) and rec.get("execution") is not None


def is_ablation(rec: dict) -> bool:
    """A run of a Table II variant (not a full method)."""
    return bool(rec.get("ablation"))


def table1_records(records: Iterable[dict]) -> list[dict]:
    """The records Table I compares: the full methods, without the ablation variants."""
    return [r for r in records if not is_ablation(r)]


def method_stats(method: str, records: list[dict], group: str = "all") -> MethodStats:
    """Table I quantities of ``method`` over ``records`` (all of that method)."""
    ok = [r for r in records if validated(r)]
    ex = [r for r in records if executed(r)]
    simulated = any((r.get("options") or {}).get("simulate") for r in records)

    def metric(name):
        return _mean((r["planning"].get("metrics") or {}).get(name) for r in ok)

    cost = [r.get("cost") or {} for r in records]
    wall = [c.get("wall_time") for c in cost if c.get("wall_time") is not None]
    cl_ok = sum(bool(r["execution"].get("success")) for r in ex)
    coll = sum(bool(r["execution"].get("collided")) for r in ex)
    return MethodStats(
        method=method, label=method_label(method), group=group, runs=len(records),
        scenes=len({r["scene_id"] for r in records}),
        crashed=sum(r.get("outcome") == "crashed" for r in records), validated=len(ok),
        planning_success_pct=_pct(len(ok), len(records)),
        gear_shifts=metric("gear_shifts"), mean_abs_curvature=metric("mean_abs_curvature"),
        max_abs_dcurvature_ds=metric("max_abs_dcurvature_ds"),
        terminal_position_error=metric("terminal_position_error"),
        terminal_heading_error_deg=metric("terminal_heading_error_deg"),
        simulated=simulated, executed=len(ex), closed_loop_success=cl_ok,
        closed_loop_success_pct=_pct(cl_ok, len(records)) if simulated else None,
        collisions=coll, collision_pct=_pct(coll, len(ex)) if simulated else None,
        wall_time_median=_median(wall), wall_time_p95=_quantile(wall, 0.95),
        cpu_time_median=_median(c.get("cpu_time") for c in cost),
        peak_rss_mb_median=_median(c.get("peak_rss_mb") for c in cost),
        peak_rss_mb_max=max((c["peak_rss_mb"] for c in cost if c.get("peak_rss_mb") is not None), default=None),
        in_place_rotation_deg=metric("in_place_rotation_deg"),
    )


def by_method(records: Iterable[dict]) -> dict[str, list[dict]]:
    """Records grouped by method, methods in the paper's row order."""
    groups: dict[str, list[dict]] = {}
    for r in records:
        groups.setdefault(r["method"], []).append(r)
    return {m: groups[m] for m in sorted(groups, key=method_order)}


def families(records: Iterable[dict]) -> list[str]:
    """Families in order of first appearance."""
    out: list[str] = []
    for r in records:
        fam = (r.get("scene") or {}).get("family") or "unknown"
        if fam not in out:
            out.append(fam)
    return out


def table1(records: list[dict]) -> list[MethodStats]:
    """Table I rows over all records, one per method."""
    return [method_stats(m, rs) for m, rs in by_method(records).items()]


def table2_records(records: Iterable[dict]) -> list[dict]:
    """The records Table II is made of: SE-LLM-OCP runs, full method and variants; [] when no
    record is an ablation variant."""
    se = [r for r in records if r["method"].partition("[")[0] in DECIDER_PLANNERS]
    return se if any(is_ablation(r) for r in se) else []


def ablation_label(rec: dict) -> str:
    """The paper's Table II row label of a record."""
    name = rec.get("ablation")
    return ABLATIONS.get(name, name) if name else FULL_METHOD


def table2(records: list[dict]) -> list[MethodStats]:
    """Table II rows (label = the paper's configuration name): each ablation variant in the
    paper's order, then the full method; [] when there are no variants."""
    order = [*ABLATIONS.values(), FULL_METHOD]
    rows = [replace(method_stats(m, rs), label=ablation_label(rs[0])) for m, rs in by_method(table2_records(records)).items()]
    return sorted(rows, key=lambda s: (order.index(s.label) if s.label in order else len(ABLATIONS), s.label == FULL_METHOD))


def family_tables(records: list[dict]) -> dict[str, list[MethodStats]]:
    """Table I rows per scene family."""
    out = {}
    for fam in families(records):
        sub = [r for r in records if ((r.get("scene") or {}).get("family") or "unknown") == fam]
        out[fam] = [method_stats(m, rs, group=fam) for m, rs in by_method(sub).items()]
    return out


# -- formatting ------------------------------------------------------------------------------------
def fmt(value: float | None, digits: int = 3) -> str:
    return NA if value is None else f"{value:.{digits}f}"


def pct_cell(pct: float | None, num: int, den: int) -> str:
    return NA if pct is None else f"{pct:.1f} ({num}/{den})"


def row_cells(s: MethodStats) -> list[str]:
    """The paper's columns of one row as text."""
    return [
        s.label, str(s.runs), pct_cell(s.planning_success_pct, s.validated, s.runs),
        fmt(s.gear_shifts), fmt(s.mean_abs_curvature), fmt(s.max_abs_dcurvature_ds),
        fmt(s.terminal_position_error), fmt(s.terminal_heading_error_deg),
        pct_cell(s.closed_loop_success_pct, s.closed_loop_success, s.runs),
        pct_cell(s.collision_pct, s.collisions, s.executed),
    ]


def markdown_table(header: Iterable[str], rows: Iterable[Iterable[str]]) -> str:
    """A GitHub-flavoured Markdown table (pipes inside cells escaped)."""
    def cell(c) -> str:
        return str(c).replace("|", "\\|")

    header = list(header)
    lines = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def matrix(records: list[dict], value) -> tuple[list[str], list[list[str]]]:
    """Family x method table of ``value(MethodStats) -> str``."""
    methods = list(by_method(records))
    fam_tables = family_tables(records)
    header = ["Family", *[method_label(m) for m in methods]]
    rows = []
    for fam, stats in fam_tables.items():
        cell = {s.method: value(s) for s in stats}
        rows.append([fam, *[cell.get(m, "—") for m in methods]])
    return header, rows


def status_counts(records: list[dict]) -> dict[str, dict[str, int]]:
    """method -> planning status (or ``crashed:<stage>``) -> count."""
    out: dict[str, dict[str, int]] = {}
    for m, rs in by_method(records).items():
        c: dict[str, int] = {}
        for r in rs:
            key = f"crashed:{(r.get('error') or {}).get('stage', '?')}" if r.get("outcome") == "crashed" else r["planning"]["status"]
            c[key] = c.get(key, 0) + 1
        out[m] = dict(sorted(c.items()))
    return out


def cost_rows(stats: list[MethodStats]) -> list[list[str]]:
    return [[s.label, str(s.runs), fmt(s.wall_time_median, 2), fmt(s.wall_time_p95, 2), fmt(s.cpu_time_median, 2),
             fmt(s.peak_rss_mb_median, 0), fmt(s.peak_rss_mb_max, 0)] for s in stats]


ROTATION_HEADER = ("Method", "Runs", "Succ. (%)", "mean |κ| translating (1/m)", "in-place rotation (deg)")
COST_HEADER = ("Method", "Runs", "Wall median (s)", "Wall p95 (s)", "CPU median (s)", "Peak RSS median (MB)",
               "Peak RSS max (MB)")


def paper_rows() -> list[list[str]]:
    return [[label, "", *[NA if v is None else (f"{v:.1f}" if i in (0, 6, 7) else f"{v:.3f}") for i, v in enumerate(vals)]]
            for label, vals in PAPER_TABLE1.items()]


def table1_markdown(records: list[dict], *, title: str = "Table I", context: str = "") -> str:
    """The whole ``table1.md`` text (ablation variants left out: they are Table II)."""
    records = table1_records(records)
    stats = table1(records)
    out = [f"# {title}: planning quality and closed-loop performance", ""]
    if context:
        out += [context, ""]
    out += [markdown_table(COLUMNS, [row_cells(s) for s in stats]), ""]
    out += [
        "Succ. and CL succ. over all runs; gear shifts, |κ|, |dκ/ds| and terminal errors averaged over validated "
        "runs (terminal errors of the planned trajectory; n/a: no comparable terminal pose, e.g. HA*); Coll. over "
        "runs that entered execution (validated runs), counting an obstacle collision or boundary violation once "
        "per run. CL columns are n/a without --simulate. Counts in parentheses.", "",
        "## Per family: planning success (%)", "",
        markdown_table(*matrix(records, lambda s: pct_cell(s.planning_success_pct, s.validated, s.runs))), "",
        "## Per family: closed-loop success (%)", "",
        markdown_table(*matrix(records, lambda s: pct_cell(s.closed_loop_success_pct, s.closed_loop_success, s.runs))), "",
        "## Per family: collision rate among executed runs (%)", "",
        markdown_table(*matrix(records, lambda s: pct_cell(s.collision_pct, s.collisions, s.executed))), "",
        "## Per family: Table I", "",
    ]
    for fam, fstats in family_tables(records).items():
        out += [f"### {fam}", "", markdown_table(COLUMNS, [row_cells(s) for s in fstats]), ""]
    if any(s.in_place_rotation_deg for s in stats):  # robot scenes (metrics: validation.metrics)
        out += ["## Turning in place (robot scenes)", "",
                markdown_table(ROTATION_HEADER, [[s.label, str(s.runs), pct_cell(s.planning_success_pct, s.validated, s.runs),
                                                  fmt(s.mean_abs_curvature), fmt(s.in_place_rotation_deg, 1)]
                                                 for s in stats]), "",
                "|κ| of a robot is measured over its translating samples only (curvature is undefined for a "
                "rotation in place); the rotation column is the total heading change while not translating, "
                "averaged over validated runs.", ""]
    out += ["## Planning statuses", ""]
    out += [f"* {method_label(m)}: " + ", ".join(f"{k} {v}" for k, v in c.items()) for m, c in status_counts(records).items()]
    out += ["", "## Cost per run (wall time, CPU time, peak resident memory of the run's process)", "",
            markdown_table(COST_HEADER, cost_rows(stats)), "",
            "## The paper's Table I (its own 38-scene benchmark, LLM decider; for reference)", "",
            markdown_table(COLUMNS, paper_rows()), ""]
    return "\n".join(out)


def table1_csv(records: list[dict]) -> str:
    """CSV text: one row per (group, method), group ``all`` first, then each family (ablation
    variants left out)."""
    records = table1_records(records)
    return stats_csv(table1(records) + [s for fs in family_tables(records).values() for s in fs])


def stats_csv(rows: list[MethodStats]) -> str:
    """CSV text of ``rows``: every :class:`MethodStats` field, full precision, empty = None."""
    buf = io.StringIO()
    fields = list(MethodStats.__dataclass_fields__)
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    for s in rows:
        writer.writerow({k: ("" if v is None else v) for k, v in asdict(s).items()})
    return buf.getvalue()


TABLE2_NOTE = ("Succ. and CL succ. over all runs; Coll. over runs that entered execution (validated runs), "
               "counting an obstacle collision or boundary violation once per run; CL columns are n/a without "
               "--simulate. Counts in parentheses. Each variant removes one component of SE-LLM-OCP, everything else "
               "held fixed (scenes, decider, attempts, budget, vehicle, controller): w/o evolved knowledge = the empty "
               "knowledge base instead of --kb; w/o failure feedback = no diagnostics to later attempts, same attempt "
               "limit; w/o soft constraints = every intermediate endpoint treated as a task goal "
               "(the goal region of the final segment and the goal weights) instead of its adaptive terminal region. "
               "Full method = the SE-LLM-OCP row of Table I.")


def table2_cells(s: MethodStats) -> list[str]:
    """The Table II columns of one row as text."""
    return [s.label, str(s.runs), pct_cell(s.planning_success_pct, s.validated, s.runs),
            pct_cell(s.closed_loop_success_pct, s.closed_loop_success, s.runs),
            pct_cell(s.collision_pct, s.collisions, s.executed)]


def paper_table2_rows() -> list[list[str]]:
    return [[label, "", *(f"{v:.1f}" for v in vals)] for label, vals in PAPER_TABLE2.items()]


def table2_markdown(records: list[dict], *, context: str = "") -> str:
    """The whole ``table2.md`` text."""
    stats = table2(records)
    out = ["# Table II: component ablations", ""]
    if context:
        out += [context, ""]
    out += [markdown_table(TABLE2_COLUMNS, [table2_cells(s) for s in stats]), "", TABLE2_NOTE, "",
            "## Planning statuses", ""]
    labels = {s.method: s.label for s in stats}
    out += [f"* {labels.get(m, m)}: " + ", ".join(f"{k} {v}" for k, v in c.items())
            for m, c in status_counts(table2_records(records)).items()]
    out += ["", "## Cost per run", "", markdown_table(COST_HEADER, cost_rows(stats)), "",
            "## The paper's Table II (its own 38-scene benchmark, LLM decider; for reference)", "",
            markdown_table(TABLE2_COLUMNS, paper_table2_rows()), ""]
    return "\n".join(out)


def write_table2(records: list[dict], out: str | Path, *, context: str = "") -> tuple[Path, Path] | None:
    """Write ``table2.md`` and ``table2.csv`` into ``out`` when ``records`` hold ablation
    variants; returns their paths, or None (nothing written)."""
    stats = table2(records)
    if not stats:
        return None
    return _write_pair(out, "table2", table2_markdown(records, context=context), stats_csv(stats))


def write_tables(records: list[dict], out: str | Path, *, context: str = "") -> tuple[Path, Path]:
    """Write ``table1.md`` and ``table1.csv`` into ``out``; returns their paths."""
    return _write_pair(out, "table1", table1_markdown(records, context=context), table1_csv(records))


def _write_pair(out: str | Path, stem: str, md_text: str, csv_text: str) -> tuple[Path, Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    md, cs = out / f"{stem}.md", out / f"{stem}.csv"
    md.write_text(redact_text(md_text), encoding="utf-8")
    cs.write_text(redact_text(csv_text), encoding="utf-8")
    return md, cs
