from typer.testing import CliRunner

import parkmind.bench
from parkmind.cli.main import app

runner = CliRunner()


def test_bench_then_report(tmp_path, small_suite):
    out = tmp_path / "b"
    res = runner.invoke(app, ["bench", "--suite", small_suite, "--planners", "hybrid-astar", "--simulate",
                              "--workers", "0", "--out", str(out), "--no-figures"])
    assert res.exit_code == 0, res.output
    assert "3 runs (0 resumed): 3 validated, 0 failed, 0 crashed, 3 closed-loop successes" in res.output
    assert (out / "records.jsonl").exists() and (out / "report.html").exists()
    res = runner.invoke(app, ["bench", "--suite", small_suite, "--planners", "hybrid-astar", "--simulate",
                              "--workers", "0", "--out", str(out), "--resume", "--no-figures"])
    assert res.exit_code == 0 and "3 runs (3 resumed)" in res.output
    res = runner.invoke(app, ["report", str(out), "--no-figures"])
    assert res.exit_code == 0 and "3 records" in res.output


def test_bad_input_is_exit_2(tmp_path):
    res = runner.invoke(app, ["bench", "--planners", "nope", "--out", str(tmp_path / "b")])
    assert res.exit_code == 2 and "error: unknown planner(s) nope" in res.output
    res = runner.invoke(app, ["report", str(tmp_path / "missing")])
    assert res.exit_code == 2 and "no benchmark records" in res.output


def test_crashed_run_is_exit_1(tmp_path, fake_planners):
    res = runner.invoke(app, ["bench", "--suite", "angled-01,garage-01", "--planners", f"{fake_planners}:raising",
                              "--workers", "0", "--out", str(tmp_path / "b"), "--no-figures"])
    assert res.exit_code == 1 and "1 crashed" in res.output


def test_ctrl_c_is_exit_130(tmp_path, monkeypatch):
    def interrupted(config, out, *, progress, **kw):
        from parkmind.bench.sweep import Tally

        progress(Tally(total=5, skipped=1, done=3), None)
        raise KeyboardInterrupt

    monkeypatch.setattr(parkmind.bench, "run_bench", interrupted)
    res = runner.invoke(app, ["bench", "--suite", "angled-01", "--planners", "hybrid-astar", "--workers", "0",
                              "--out", str(tmp_path / "b")])
    assert res.exit_code == 130
    assert "interrupted: 2 finished run(s)" in res.output and "--resume" in res.output


def test_ablations_option_reaches_the_config(tmp_path, monkeypatch):
    seen = []

    def fake(config, out, **kw):
        seen.append(config)
        raise KeyboardInterrupt

    monkeypatch.setattr(parkmind.bench, "run_bench", fake)
    res = runner.invoke(app, ["bench", "--suite", "bay-reverse-01", "--planners", "se-llm-ocp", "--workers", "0",
                              "--ablations", "no-feedback, no-soft-constraints", "--out", str(tmp_path / "b")])
    assert res.exit_code == 130 and seen[0].ablations == ("no-feedback", "no-soft-constraints")
    res = runner.invoke(app, ["bench", "--planners", "se-llm-ocp", "--workers", "0", "--out", str(tmp_path / "b")])
    assert seen[1].ablations == ()
    res = runner.invoke(app, ["bench", "--planners", "se-llm-ocp", "--ablations", "no-llm", "--out", str(tmp_path / "b")])
    assert res.exit_code == 2 and "unknown ablation(s) no-llm; choose from no-knowledge, no-feedback" in res.output
    res = runner.invoke(app, ["bench", "--planners", "se-llm-ocp", "--ablations", "no-knowledge", "--kb", "empty",
                              "--out", str(tmp_path / "b")])
    assert res.exit_code == 2 and "needs a non-empty knowledge base" in res.output
    assert len(seen) == 2


def test_report_rebuilds_table2(tmp_path):
    out = tmp_path / "b"
    res = runner.invoke(app, ["bench", "--suite", "bay-reverse-01", "--planners", "se-llm-ocp", "--ablations",
                              "no-feedback", "--budget", "30", "--workers", "0", "--out", str(out), "--no-figures"])
    assert res.exit_code == 0, res.output
    assert "2 runs (0 resumed)" in res.output and "table2.md" in res.output
    (out / "table2.md").unlink()
    res = runner.invoke(app, ["report", str(out), "--no-figures"])
    assert res.exit_code == 0 and "2 records" in res.output and "table2.md" in res.output
    assert "| w/o failure feedback | 1 |" in (out / "table2.md").read_text()
