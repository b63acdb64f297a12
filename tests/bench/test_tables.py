import csv
import io
from dataclasses import replace

import pytest

from parkmind.bench.tables import (
    family_tables,
    method_label,
    table1,
    table1_csv,
    table1_markdown,
    table1_records,
    table2,
    table2_markdown,
    write_table2,
    write_tables,
)


def _metrics(g, k, dk, pos, ori):
    return {"gear_shifts": g, "mean_abs_curvature": k, "max_abs_dcurvature_ds": dk, "terminal_position_error": pos,
            "terminal_heading_error_deg": ori, "path_length": 10.0, "duration": 20.0}


def _rec(method, scene, family, *, success, metrics=None, execution=None, crashed=False, simulate=True, stage="plan"):
    planning = None if crashed and stage != "execute" else {
        "success": success, "status": "validated" if success else "validation_failed", "metrics": metrics}
    return {"run_key": f"{method}-{scene}-{len(str(metrics))}-{success}-{crashed}", "method": method,
            "scene_id": scene, "scene": {"family": family}, "options": {"simulate": simulate},
            "outcome": "crashed" if crashed else ("validated" if success else "failed"),
            "planning": planning, "execution": execution,
            "error": {"stage": stage} if crashed else None,
            "cost": {"wall_time": 1.0, "cpu_time": 0.5, "peak_rss_mb": 100.0}}


def _exec(success, collided):
    return {"success": success, "status": "reached" if success else ("collision" if collided else "goal_missed"),
            "collided": collided}


@pytest.fixture
def records():
    m = "smc-ocp"
    return [
        _rec(m, "s1", "bay", success=True, metrics=_metrics(2, 0.1, 1.0, 0.01, 0.1), execution=_exec(True, False)),
        _rec(m, "s2", "bay", success=True, metrics=_metrics(4, 0.3, 3.0, 0.03, 0.3), execution=_exec(False, True)),
        # planning failed but produced a trajectory with metrics: must not enter the quality means
        _rec(m, "s3", "garage", success=False, metrics=_metrics(100, 9.0, 90.0, 5.0, 50.0)),
        _rec(m, "s4", "garage", success=False, crashed=True),
        # validated, but the closed loop crashed: a run (CL failure), not an executed one
        _rec(m, "s5", "garage", success=True, metrics=_metrics(3, 0.2, 2.0, 0.02, 0.2), crashed=True, stage="execute"),
        _rec("hybrid-astar", "s1", "bay", success=True, metrics=_metrics(1, 0.2, 4.0, None, None),
             execution=_exec(False, False)),
    ]


def test_conditioning(records):
    rows = {s.method: s for s in table1(records)}
    s = rows["smc-ocp"]
    assert s.runs == 5 and s.validated == 3 and s.crashed == 2
    assert s.planning_success_pct == pytest.approx(60.0)
    # quality over the three validated runs only
    assert s.gear_shifts == pytest.approx(3.0)
    assert s.mean_abs_curvature == pytest.approx(0.2)
    assert s.max_abs_dcurvature_ds == pytest.approx(2.0)
    assert s.terminal_position_error == pytest.approx(0.02)
    assert s.terminal_heading_error_deg == pytest.approx(0.2)
    # closed-loop success over all runs, collisions over the runs that entered execution
    assert s.executed == 2 and s.closed_loop_success == 1 and s.collisions == 1
    assert s.closed_loop_success_pct == pytest.approx(20.0)
    assert s.collision_pct == pytest.approx(50.0)
    ha = rows["hybrid-astar"]
    assert ha.terminal_position_error is None and ha.terminal_heading_error_deg is None
    assert ha.collision_pct == 0.0 and ha.closed_loop_success_pct == 0.0


def test_paper_row_order_and_labels(records):
    assert [s.label for s in table1(records)] == ["HA*", "SMC-OCP"]
    assert method_label("se-llm-ocp[openai:gpt]") == "SE-LLM-OCP (openai:gpt)"


def test_no_simulation_means_na_closed_loop(records):
    for r in records:
        r["options"]["simulate"] = False
        r["execution"] = None
    s = {s.method: s for s in table1(records)}["smc-ocp"]
    assert s.closed_loop_success_pct is None and s.collision_pct is None
    md = table1_markdown(records)
    assert "| SMC-OCP | 5 | 60.0 (3/5) | 3.000 | 0.200 | 2.000 | 0.020 | 0.200 | n/a | n/a |" in md


def test_family_breakdown(records):
    fam = family_tables(records)
    assert list(fam) == ["bay", "garage"]
    bay = {s.method: s for s in fam["bay"]}["smc-ocp"]
    garage = {s.method: s for s in fam["garage"]}["smc-ocp"]
    assert (bay.runs, bay.validated, bay.collisions, bay.executed) == (2, 2, 1, 2)
    assert (garage.runs, garage.validated, garage.executed) == (3, 1, 0)
    assert garage.collision_pct is None  # nothing executed: no rate


def test_markdown_and_csv(records, tmp_path):
    md_path, csv_path = write_tables(records, tmp_path)
    md = md_path.read_text()
    assert "| HA* | 1 | 100.0 (1/1) | 1.000 | 0.200 | 4.000 | n/a | n/a | 0.0 (0/1) | 0.0 (0/1) |" in md
    assert "Mean \\|κ\\|" in md  # pipes in headers escaped
    assert "### garage" in md and "crashed:plan 1" in md
    rows = list(csv.DictReader(io.StringIO(csv_path.read_text())))
    assert csv_path.read_text() == table1_csv(records)
    all_smc = next(r for r in rows if r["group"] == "all" and r["method"] == "smc-ocp")
    assert float(all_smc["collision_pct"]) == 50.0 and all_smc["collisions"] == "1" and all_smc["executed"] == "2"
    ha = next(r for r in rows if r["group"] == "all" and r["method"] == "hybrid-astar")
    assert ha["terminal_position_error"] == ""
    assert {r["group"] for r in rows} == {"all", "bay", "garage"}


# -- Table II ------------------------------------------------------------------------------------
def _abl(ablation, scene, **kw):
    method = "se-llm-ocp[geometric" + (f",{ablation}]" if ablation else "]")
    m = _metrics(2, 0.1, 1.0, 0.01, 0.1)
    rec = _rec(method, scene, "bay", metrics=m, **kw)
    rec["ablation"] = ablation
    rec["run_key"] += str(ablation)
    return rec


@pytest.fixture
def ablation_records():
    ok, coll = _exec(True, False), _exec(False, True)
    return [  # variants first and out of the paper's order: the table orders its rows
        _abl("no-soft-constraints", "s1", success=True, execution=coll),
        _abl("no-soft-constraints", "s2", success=True, execution=ok),
        _abl("no-soft-constraints", "s3", success=True, crashed=True, stage="execute"),  # not executed
        _abl("no-soft-constraints", "s4", success=False, execution=coll),  # planning failed: never counts as executed
        _abl("no-feedback", "s1", success=True, execution=ok),
        _abl("no-feedback", "s2", success=False),
        _abl("no-feedback", "s3", success=False),
        _abl("no-feedback", "s4", success=False, crashed=True),
        _abl(None, "s1", success=True, execution=ok),
        _abl(None, "s2", success=True, execution=ok),
        _abl(None, "s3", success=True, execution=coll),
        _abl(None, "s4", success=False),
        _rec("hybrid-astar", "s1", "bay", success=True, metrics=_metrics(1, 0.2, 4.0, None, None), execution=ok),
    ]


TABLE2_ROWS = ["| w/o failure feedback | 4 | 25.0 (1/4) | 25.0 (1/4) | 0.0 (0/1) |",
               "| w/o soft constraints | 4 | 75.0 (3/4) | 25.0 (1/4) | 50.0 (1/2) |",
               "| Full method | 4 | 75.0 (3/4) | 50.0 (2/4) | 33.3 (1/3) |"]


def test_table2_rows_and_conditioning(ablation_records):
    rows = table2(ablation_records)
    assert [s.label for s in rows] == ["w/o failure feedback", "w/o soft constraints", "Full method"]
    assert [s.method for s in rows] == ["se-llm-ocp[geometric,no-feedback]", "se-llm-ocp[geometric,no-soft-constraints]",
                                        "se-llm-ocp[geometric]"]
    nofb, nosoft, full = rows
    assert (full.planning_success_pct, full.closed_loop_success_pct) == (75.0, 50.0)
    assert full.collision_pct == pytest.approx(100 / 3) and full.executed == 3
    assert (nosoft.executed, nosoft.collisions, nosoft.collision_pct) == (2, 1, 50.0)
    assert (nofb.runs, nofb.crashed, nofb.executed, nofb.collision_pct) == (4, 1, 1, 0.0)
    # the full-method row is Table I's SE-LLM-OCP row (same records, same computation)
    t1 = {s.method: s for s in table1(table1_records(ablation_records))}["se-llm-ocp[geometric]"]
    assert replace(t1, label="Full method") == full


def test_table1_leaves_the_variants_to_table2(ablation_records, tmp_path):
    md_path, csv_path = write_tables(ablation_records, tmp_path)
    md = md_path.read_text()
    assert "w/o" not in md and "no-feedback" not in md and "| SE-LLM-OCP (geometric) | 4 | 75.0 (3/4) |" in md
    assert {r["method"] for r in csv.DictReader(io.StringIO(csv_path.read_text()))} == {
        "hybrid-astar", "se-llm-ocp[geometric]"}
    assert method_label("se-llm-ocp[geometric,no-feedback]") == "SE-LLM-OCP (geometric, w/o failure feedback)"


def test_table2_files(ablation_records, tmp_path):
    md_path, csv_path = write_table2(ablation_records, tmp_path, context="ctx")
    md = md_path.read_text()
    assert md.startswith("# Table II: component ablations\n\nctx\n")
    assert "| Configuration | Runs | Planning succ. (%) | CL succ. (%) | Coll. (%) |\n|---|---|---|---|---|\n" + \
        "\n".join(TABLE2_ROWS) + "\n" in md
    assert "| w/o evolved knowledge |  | 85.1 | 74.6 | 12.4 |" in md  # the paper's table, for reference
    assert "* w/o failure feedback: crashed:plan 1, validated 1, validation_failed 2" in md
    rows = list(csv.DictReader(io.StringIO(csv_path.read_text())))
    assert [r["label"] for r in rows] == ["w/o failure feedback", "w/o soft constraints", "Full method"]
    assert float(rows[1]["collision_pct"]) == 50.0 and rows[1]["executed"] == "2" and rows[2]["validated"] == "3"
    # without --simulate the closed-loop columns are n/a
    for r in ablation_records:
        r["options"]["simulate"] = False
        r["execution"] = None
    assert "| Full method | 4 | 75.0 (3/4) | n/a | n/a |" in table2_markdown(ablation_records)


def test_no_table2_without_variants(records, tmp_path):
    assert table2(records) == [] and write_table2(records, tmp_path) is None
    assert not (tmp_path / "table2.md").exists()
