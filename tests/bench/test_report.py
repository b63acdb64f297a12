import json
import re
import shutil

import pytest

from parkmind.bench import BenchConfig, InlineExecutor, build_outputs, read_records, run_bench
from parkmind.errors import ConfigError


@pytest.fixture(scope="module")
def bench_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "b"
    config = BenchConfig(suite="angled-01,garage-01,bay-reverse-01", planners=("hybrid-astar",), simulate=True)
    summary = run_bench(config, out, executor=InlineExecutor())
    assert summary.outputs is not None
    return out


def test_report_is_self_contained(bench_dir):
    text = (bench_dir / "report.html").read_text(encoding="utf-8")
    refs = re.findall(r"""\b(?:src|href)\s*=\s*["']([^"']*)["']""", text, flags=re.IGNORECASE)
    assert refs and all(r.startswith("data:") or r.startswith("#") for r in refs)
    assert not re.search(r"<(script|link|iframe|object|embed)\b", text, flags=re.IGNORECASE)
    assert "url(" not in text  # no external CSS resources
    assert text.count("<img") == 3 and text.count("data:image/png;base64,") == 3
    assert "Planning quality and closed-loop performance" in text and "HA*" in text


def test_outputs_written(bench_dir):
    assert sorted(p.name for p in (bench_dir / "figures").iterdir()) == ["angled-01.png", "bay-reverse-01.png",
                                                                          "garage-01.png"]
    md = (bench_dir / "table1.md").read_text()
    assert "| HA* | 3 | 100.0 (3/3) |" in md and "## Per family" in md
    assert (bench_dir / "table1.csv").read_text().startswith("method,label,group,")


def _stripped_copy(folder, tmp_path, table: str):
    """A copy of ``folder`` without its tables, report, figures and manifest (settings are
    optional for the report); returns it and ``<table>.csv`` as it was."""
    copy = tmp_path / "copy"
    shutil.copytree(folder, copy)
    before = (copy / f"{table}.csv").read_text()
    for path in [*copy.glob("table*.*"), copy / "report.html", copy / "bench.json"]:
        path.unlink()
    shutil.rmtree(copy / "figures", ignore_errors=True)
    return copy, before


def test_report_rebuilds_from_records_only(bench_dir, tmp_path):
    copy, before = _stripped_copy(bench_dir, tmp_path, "table1")
    outputs = build_outputs(copy)
    assert outputs.records == 3 and len(outputs.figures) == 3
    assert (copy / "table1.csv").read_text() == before


def test_report_without_scene_copies_or_records(bench_dir, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(bench_dir, copy)
    shutil.rmtree(copy / "scenes")  # falls back to the specs (built-in names)
    assert len(build_outputs(copy).figures) == 3
    with pytest.raises(ConfigError, match="no benchmark records"):
        build_outputs(tmp_path / "empty")


@pytest.fixture(scope="module")
def ablation_dir(tmp_path_factory):
    """A real Table II sweep on one cheap scene: the full method and two variants (≈ 7 s)."""
    out = tmp_path_factory.mktemp("bench") / "abl"
    config = BenchConfig(suite="bay-reverse-01", planners=("se-llm-ocp",), simulate=True, budget=30.0,
                         ablations=("no-soft-constraints", "no-feedback"))
    summary = run_bench(config, out, executor=InlineExecutor(), figures=False)
    assert summary.tally.done == 3 and summary.outputs.table2_md == out / "table2.md"
    return out


def test_table2_from_a_real_sweep(ablation_dir):
    recs = {r["ablation"]: r for r in read_records(ablation_dir / "records.jsonl").records}
    assert set(recs) == {None, "no-feedback", "no-soft-constraints"}
    assert recs["no-feedback"]["method"] == "se-llm-ocp[geometric,no-feedback]"
    # the switch acts: every intermediate endpoint pinned to its anchor changes the solution
    assert recs[None]["trajectory"] is not None
    assert recs["no-soft-constraints"]["trajectory"] != recs[None]["trajectory"]
    md = (ablation_dir / "table2.md").read_text()
    labels = [line.split("|")[1].strip() for line in md.splitlines() if line.startswith("| w/o") or line.startswith("| Full")]
    assert labels[:3] == ["w/o failure feedback", "w/o soft constraints", "Full method"]
    table1 = (ablation_dir / "table1.md").read_text()
    assert "| SE-LLM-OCP (geometric) | 1 |" in table1 and "w/o" not in table1
    text = (ablation_dir / "report.html").read_text(encoding="utf-8")
    assert "Table II: component ablations" in text and "<td>w/o soft constraints</td>" in text
    assert "SE-LLM-OCP (geometric, w/o" not in text  # variants only in Table II, not in Table I's sections
    manifest = json.loads((ablation_dir / "bench.json").read_text())
    assert manifest["config"]["ablations"] == ["no-soft-constraints", "no-feedback"]


def test_table2_rebuilds_from_records_only(ablation_dir, tmp_path):
    copy, before = _stripped_copy(ablation_dir, tmp_path, "table2")
    outputs = build_outputs(copy, figures=False)
    assert outputs.table2_csv.read_text() == before and "Table II" in outputs.report.read_text(encoding="utf-8")
    assert "| Full method | 1 |" in outputs.table2_md.read_text()
