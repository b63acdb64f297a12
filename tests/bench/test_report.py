import re
import shutil

import pytest

from parkmind.bench import BenchConfig, InlineExecutor, build_outputs, run_bench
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


def test_report_rebuilds_from_records_only(bench_dir, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(bench_dir, copy)
    before = (copy / "table1.csv").read_text()
    for name in ("table1.md", "table1.csv", "report.html"):
        (copy / name).unlink()
    shutil.rmtree(copy / "figures")
    (copy / "bench.json").unlink()  # settings are optional for the report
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
