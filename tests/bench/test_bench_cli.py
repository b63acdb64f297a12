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
