"""Outputs of a benchmark folder, rebuilt from its records alone: tables, figures, report.html.

:func:`build_outputs` reads ``records.jsonl`` (and ``bench.json`` for the settings, if present),
writes ``table1.md`` / ``table1.csv`` (:mod:`parkmind.bench.tables`), ``table2.md`` /
``table2.csv`` when the records hold ablation variants (Table II), one figure per scene in
``figures/<scene id>.png`` (:func:`parkmind.viz.comparison_plot.render_comparison`: every
method's planned trajectory side by side, run 0 of each method, no best-run selection) and a
single self-contained ``report.html``: the tables, a scene-by-method outcome matrix and the
figures embedded as base64 PNG data URIs, with inline CSS and no script, so the file can be
mailed or archived alone. Scenes are read from the copies in ``scenes/<id>.json`` that the
benchmark wrote (so the report does not depend on the original scene files), else from the
record's scene spec; a scene that cannot be read gets no figure, with a note. Everything but
Table II (per-family tables, statuses, cost, outcome matrix, figures) is about Table I's
methods: the ablation variants appear only in Table II.
"""

from __future__ import annotations

import base64
import html
import json
from dataclasses import dataclass
from pathlib import Path

from parkmind.bench import tables as T
from parkmind.bench.records import RECORDS_FILE, read_records
from parkmind.errors import ConfigError, ParkmindError
from parkmind.redact import redact_text

MANIFEST_FILE = "bench.json"
REPORT_FILE = "report.html"
SCENES_DIR = "scenes"
FIGURES_DIR = "figures"

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;margin:24px;color:#1f2328;max-width:1800px}
h1{font-size:1.6em}h2{font-size:1.25em;margin-top:1.6em;border-bottom:1px solid #d0d7de}h3{font-size:1.05em}
table{border-collapse:collapse;margin:8px 0 12px 0;font-size:0.9em}
th,td{border:1px solid #d0d7de;padding:3px 8px;text-align:right;white-space:nowrap}
th{background:#f6f8fa}td:first-child,th:first-child{text-align:left}
.ok{color:#2f7a4c;font-weight:600}.fail{color:#a84141;font-weight:600}.muted{color:#6b7075}
.note{font-size:0.9em;color:#444;max-width:1100px}
img{max-width:100%;height:auto;border:1px solid #eee}
code{background:#f6f8fa;padding:1px 4px}
"""


@dataclass(frozen=True)
class Outputs:
    """Paths written by :func:`build_outputs` (``table2_*`` None: no ablation variants)."""

    table_md: Path
    table_csv: Path
    report: Path
    figures: tuple[Path, ...]
    records: int
    truncated: bool
    table2_md: Path | None = None
    table2_csv: Path | None = None


def read_manifest(out: Path) -> dict:
    p = Path(out) / MANIFEST_FILE
    if not p.exists():
        return {}
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def context_line(manifest: dict, records: list[dict]) -> str:
    """One paragraph of settings for the tables."""
    cfg = manifest.get("config", {})
    scenes = len({r["scene_id"] for r in records})
    variants = sum(T.is_ablation(r) for r in records)
    parts = [f"{len(records)} runs{f' ({variants} of them Table II variants)' if variants else ''} on {scenes} scenes"]
    if cfg:
        dec = cfg.get("decider") or {}
        parts += [f"suite `{cfg.get('suite')}`", f"budget {cfg.get('budget')} s per run",
                  f"decider `{dec.get('name')}`" + (f" model `{dec.get('model')}`" if dec.get("model") else ""),
                  f"{cfg.get('runs')} runs per scene for stochastic deciders", f"attempts {cfg.get('attempts')}",
                  f"knowledge base `{manifest.get('knowledge_version')}`",
                  "closed loop executed" if cfg.get("simulate") else "no closed loop (run with --simulate)"]
        if cfg.get("ablations"):
            parts.append(f"ablations {', '.join(cfg['ablations'])}")
    return "; ".join(parts) + "."


def load_report_scene(out: Path, scene_id: str, spec: str | None):
    """The scene of ``scene_id``: the copy in ``scenes/``, else the spec; None if neither loads."""
    from parkmind.io import load_scene

    copy = Path(out) / SCENES_DIR / f"{scene_id}.json"
    for candidate in ([str(copy)] if copy.exists() else []) + ([spec] if spec else []):
        try:
            return load_scene(candidate)
        except ParkmindError:
            continue
    return None


def _panel(scene, method: str, rec: dict | None):
    from parkmind.scene.pose import Pose
    from parkmind.trajectory import Trajectory
    from parkmind.viz.comparison_plot import Panel

    label = T.method_label(method)
    if rec is None:
        return Panel(label, None, (), None, "not run")
    traj = None if rec.get("trajectory") is None else Trajectory.from_dict(rec["trajectory"], scene.origin)
    anchors = tuple(scene.to_local(Pose(*a)) for a in rec.get("anchors") or ())
    planning, execution = rec.get("planning") or {}, rec.get("execution")
    if rec.get("outcome") == "crashed":
        return Panel(label, traj, anchors, False, f"crashed ({(rec.get('error') or {}).get('stage')})")
    if (rec.get("options") or {}).get("simulate"):
        ok = bool(execution and execution.get("success"))
        note = planning.get("status", "") + (f" · {execution['status']}" if execution else "")
    else:
        ok, note = bool(planning.get("success")), planning.get("status", "")
    return Panel(label, traj, anchors, ok, note)


def scene_figure(out: Path, scene_id: str, recs: list[dict], methods: list[str]) -> bytes | None:
    """PNG bytes of one scene's comparison figure (run 0 of each method), or None."""
    from parkmind.viz.comparison_plot import comparison_png_bytes

    scene = load_report_scene(out, scene_id, (recs[0].get("scene") or {}).get("spec") if recs else None)
    if scene is None:
        return None
    first = {}
    for r in sorted(recs, key=lambda r: r.get("run_index", 0)):
        first.setdefault(r["method"], r)
    return comparison_png_bytes(scene, [_panel(scene, m, first.get(m)) for m in methods])


# -- HTML --------------------------------------------------------------------------------------------
def _e(text) -> str:
    return html.escape(str(text))


def html_table(header, rows) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _outcome_cell(recs: list[dict]) -> str:
    if not recs:
        return "—"
    if len(recs) == 1:
        r = recs[0]
        if r.get("outcome") == "crashed":
            return "crashed"
        p, x = r.get("planning") or {}, r.get("execution")
        cost = (r.get("cost") or {}).get("wall_time")
        text = "✓" if p.get("success") else "✗ " + p.get("status", "")
        if x is not None:
            text += " / CL " + ("✓" if x.get("success") else "✗ " + x.get("status", ""))
        return text + ("" if cost is None else f" ({cost:.1f} s)")
    ok = sum(T.validated(r) for r in recs)
    cl = sum(bool(r.get("execution") and r["execution"].get("success")) for r in recs)
    return f"{ok}/{len(recs)} validated, {cl}/{len(recs)} CL"


def scene_order(records: list[dict], manifest: dict) -> list[str]:
    """Scene ids in suite order (from the manifest), then any others in record order."""
    present = {r["scene_id"] for r in records}
    order = [e["id"] for e in manifest.get("suite", []) if e.get("id") in present]
    for r in records:
        if r["scene_id"] not in order:
            order.append(r["scene_id"])
    return order


def outcome_matrix(records: list[dict], order: list[str] | None = None) -> tuple[list[str], list[list[str]]]:
    methods = list(T.by_method(records))
    scenes: dict[str, dict[str, list[dict]]] = {sid: {} for sid in order or []}
    for r in records:
        scenes.setdefault(r["scene_id"], {}).setdefault(r["method"], []).append(r)
    header = ["Scene", "Family", *[T.method_label(m) for m in methods]]
    rows = [[sid, (next(iter(by.values()))[0].get("scene") or {}).get("family", ""),
             *[_outcome_cell(by.get(m, [])) for m in methods]] for sid, by in scenes.items()]
    return header, rows


def render_html(records: list[dict], manifest: dict, figures: dict[str, bytes | None], *, truncated: bool) -> str:
    """The report text (self-contained: inline CSS, images as data URIs, only in-page links)."""
    context = context_line(manifest, records)
    ablations = T.table2(records)
    records = T.table1_records(records)
    stats = T.table1(records)
    parts = ["<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
             "<title>parkmind benchmark report</title>", f"<style>{_CSS}</style></head><body>",
             f"<h1>parkmind benchmark: Table I{' and Table II' if ablations else ''}</h1>",
             f"<p class='note'>{_e(context)}</p>"]
    if truncated:
        parts.append("<p class='fail'>The last line of the records file was cut off (a run interrupted while "
                     "its record was written); it is ignored.</p>")
    parts += ["<h2 id='table1'>Planning quality and closed-loop performance</h2>",
              html_table(T.COLUMNS, [T.row_cells(s) for s in stats]),
              "<p class='note'>Succ. and CL succ. over all runs; quality metrics and terminal errors (of the planned "
              "trajectory) over validated runs; Coll. over runs that entered execution, an obstacle collision or "
              "boundary violation counted once per run. n/a: not applicable (HA* has no continuous terminal pose) "
              "or not measured (no --simulate).</p>"]
    if ablations:
        parts += ["<h2 id='table2'>Table II: component ablations</h2>",
                  html_table(T.TABLE2_COLUMNS, [T.table2_cells(s) for s in ablations]),
                  f"<p class='note'>{_e(T.TABLE2_NOTE)}</p>"]
    parts += ["<h2 id='families'>Per family</h2>", "<h3>Planning success (%)</h3>",
              html_table(*T.matrix(records, lambda s: T.pct_cell(s.planning_success_pct, s.validated, s.runs))),
              "<h3>Closed-loop success (%)</h3>",
              html_table(*T.matrix(records, lambda s: T.pct_cell(s.closed_loop_success_pct, s.closed_loop_success, s.runs))),
              "<h3>Collision rate among executed runs (%)</h3>",
              html_table(*T.matrix(records, lambda s: T.pct_cell(s.collision_pct, s.collisions, s.executed)))]
    for fam, fstats in T.family_tables(records).items():
        parts += [f"<h3>Table I: {_e(fam)}</h3>", html_table(T.COLUMNS, [T.row_cells(s) for s in fstats])]
    parts += ["<h2 id='statuses'>Planning statuses</h2><ul>"]
    parts += [f"<li>{_e(T.method_label(m))}: {_e(', '.join(f'{k} {v}' for k, v in c.items()))}</li>"
              for m, c in T.status_counts(records).items()]
    parts += ["</ul>", "<h2 id='cost'>Cost per run</h2>", html_table(T.COST_HEADER, T.cost_rows(stats)),
              "<p class='note'>Wall and CPU time of the whole run (scene loading, planning, closed loop) in its "
              "worker process; peak resident memory of that process during the run (docs/bench.md).</p>",
              "<h2 id='scenes'>Outcome per scene</h2>", html_table(*outcome_matrix(records, scene_order(records, manifest))),
              "<h2 id='paper'>The paper's Table I (for reference)</h2>",
              "<p class='note'>Its own 38-scene benchmark with an LLM decider; not the scenes above.</p>",
              html_table(T.COLUMNS, T.paper_rows())]
    if ablations:
        parts += ["<h3>The paper's Table II</h3>", html_table(T.TABLE2_COLUMNS, T.paper_table2_rows())]
    if figures:
        parts.append("<h2 id='figures'>Trajectories per scene</h2><p class='note'>Run 0 of each method (no best-run "
                     "selection). Green frame ✓: success (closed loop when executed, else planning); red ✗: failure."
                     "</p>")
        for sid, png in figures.items():
            parts.append(f"<h3 id='scene-{_e(sid)}'>{_e(sid)}</h3>")
            if png is None:
                parts.append("<p class='muted'>scene file not readable: no figure</p>")
            else:
                parts.append(f"<img alt='{_e(sid)}' src='data:image/png;base64,{base64.b64encode(png).decode('ascii')}'>")
    parts.append("</body></html>")
    return "\n".join(parts)


def build_outputs(out: str | Path, *, figures: bool = True) -> Outputs:
    """(Re)build every output of the benchmark folder ``out`` from its records."""
    out = Path(out)
    rf = read_records(out / RECORDS_FILE)
    if not rf.records:
        raise ConfigError(f"{out / RECORDS_FILE}: no benchmark records to report on; run `parkmind bench --out {out}` first")
    records = rf.records
    manifest = read_manifest(out)
    context = context_line(manifest, records)
    md, cs = T.write_tables(records, out, context=context)
    md2, cs2 = T.write_table2(records, out, context=context) or (None, None)
    pngs: dict[str, bytes | None] = {}
    written = []
    if figures:
        compared = T.table1_records(records)
        methods = list(T.by_method(compared))
        by_scene: dict[str, list[dict]] = {}
        for r in compared:
            by_scene.setdefault(r["scene_id"], []).append(r)
        order = scene_order(compared, manifest)
        fig_dir = out / FIGURES_DIR
        fig_dir.mkdir(parents=True, exist_ok=True)
        for sid in order:
            png = scene_figure(out, sid, by_scene[sid], methods)
            pngs[sid] = png
            if png is not None:
                path = fig_dir / f"{sid}.png"
                path.write_bytes(png)
                written.append(path)
    report = out / REPORT_FILE
    report.write_text(redact_text(render_html(records, manifest, pngs, truncated=rf.truncated)), encoding="utf-8")
    return Outputs(md, cs, report, tuple(written), len(records), rf.truncated, md2, cs2)
