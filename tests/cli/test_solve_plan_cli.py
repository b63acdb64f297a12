"""`parkmind solve`, `validate` and `plan`: exit codes 0 / 1 / 2 and the files they write."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from parkmind.cli.main import app

runner = CliRunner()
GOOD_PLAN = {"segments": [
    {"anchor": [6.0, 3.5, 0.5], "mode": "forward", "rationale": "pull past the bay"},
    {"anchor": [0.0, -3.8, 1.5707963267948966], "mode": "reverse", "rationale": "reverse into the bay"},
]}


def _write(tmp_path, name, data):
    p = tmp_path / name
    p.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return p


def test_solve_validates_writes_result_and_picture_then_validate_accepts_it(tmp_path):
    plan = _write(tmp_path, "plan.json", GOOD_PLAN)
    out, png = tmp_path / "r.json", tmp_path / "r.png"
    res = runner.invoke(app, ["solve", "bay-reverse-01", str(plan), "--out", str(out), "--png", str(png)])
    assert res.exit_code == 0, res.output
    assert "OK: validated" in res.output and out.exists() and png.stat().st_size > 10_000
    assert json.loads(out.read_text())["success"] is True
    res = runner.invoke(app, ["validate", "bay-reverse-01", str(out)])
    assert res.exit_code == 0 and "valid" in res.output


def test_validate_rejects_a_tampered_trajectory(tmp_path):
    plan = _write(tmp_path, "plan.json", GOOD_PLAN)
    out = tmp_path / "r.json"
    assert runner.invoke(app, ["solve", "bay-reverse-01", str(plan), "--out", str(out)]).exit_code == 0
    data = json.loads(out.read_text())
    k = len(data["trajectory"]["y"]) // 2
    data["trajectory"]["y"][k] -= 3.0  # push one knot into the parked cars
    bad = _write(tmp_path, "bad.json", data)
    res = runner.invoke(app, ["validate", "bay-reverse-01", str(bad)])
    assert res.exit_code == 1 and "INVALID" in res.output


def test_infeasible_plan_exits_1_with_the_reason(tmp_path):
    plan = _write(tmp_path, "plan.json", {"segments": [
        {"anchor": [0.0, -3.8, 1.5707963267948966], "mode": "forward", "rationale": "drive straight in"}]})
    res = runner.invoke(app, ["solve", "bay-reverse-01", str(plan)])
    assert res.exit_code == 1 and "FAILED" in res.output and "segment 0" in res.output


def test_bad_plan_files_exit_2_with_one_line(tmp_path):
    cases = {
        "empty.json": {"segments": []},
        "mode.json": {"segments": [{"anchor": [0.0, -3.8, 1.57079632679], "mode": "sideways", "rationale": ""}]},
        "nan.json": '{"segments": [{"anchor": [NaN, 0, 0], "mode": "forward", "rationale": ""}]}',
        "notgoal.json": {"segments": [{"anchor": [5.0, 3.0, 0.0], "mode": "forward", "rationale": ""}]},
        "broken.json": '{"segments": [',
    }
    for name, content in cases.items():
        res = runner.invoke(app, ["solve", "bay-reverse-01", str(_write(tmp_path, name, content))])
        assert res.exit_code == 2, (name, res.output)
        assert "Traceback" not in res.output and res.output.strip().count("\n") == 0, res.output
        assert res.output.startswith("error:")


def test_plan_with_geometric_decider_writes_attempts(tmp_path):
    out = tmp_path / "p.json"
    res = runner.invoke(app, ["plan", "bay-reverse-01", "--out", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["success"] and data["decider"]["name"] == "geometric" and len(data["attempts"]) >= 1
    assert all(s["rationale"] for s in data["plan"]["segments"])


def test_plan_bad_decider_settings_exit_2():
    res = runner.invoke(app, ["plan", "bay-reverse-01", "--decider", "openai"])
    assert res.exit_code == 2 and "--base-url" in res.output
    res = runner.invoke(app, ["plan", "bay-reverse-01", "--decider", "replay"])
    assert res.exit_code == 2 and "--transcript" in res.output
    res = runner.invoke(app, ["plan", "bay-reverse-01", "--decider", "oracle"])
    assert res.exit_code == 2 and "unknown decider" in res.output


def test_plan_with_a_baseline_planner_writes_the_common_json(tmp_path):
    out = tmp_path / "ha.json"
    res = runner.invoke(app, ["plan", "angled-01", "--planner", "hybrid-astar", "--out", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["planner"] == "hybrid-astar" and data["success"] and data["validation"]["ok"]
    assert {"trajectory", "metrics", "timing", "attempts", "diagnostics"} <= set(data)
    assert data["metrics"]["terminal_position_error"] is None  # HA*: not applicable (Table I dash)
    res = runner.invoke(app, ["plan", "angled-01", "--planner", "nonesuch"])
    assert res.exit_code == 2 and "unknown planner" in res.output


def test_help_texts_keep_units_and_brackets():
    """Help is plain text: Rich markup would eat [s], [m] and [x, y, theta]."""
    plan_help = runner.invoke(app, ["plan", "--help"]).output
    assert "budget [s]" in " ".join(plan_help.split())
    assert "[x, y, theta]" in runner.invoke(app, ["solve", "--help"]).output


def test_output_paths_are_checked_before_any_work(tmp_path):
    plan = _write(tmp_path, "plan.json", GOOD_PLAN)
    blocker = _write(tmp_path, "file", "not a folder")
    for args in (["solve", "bay-reverse-01", str(plan), "--png", str(tmp_path / "x.bmp")],
                 ["plan", "bay-reverse-01", "--png", str(tmp_path / "x.bmp")],
                 ["plan", "bay-reverse-01", "--record", str(blocker / "t.jsonl")],
                 ["plan", "bay-reverse-01", "--out", str(tmp_path)]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)
        assert "attempt" not in res.output  # nothing was planned


def test_simulate_revalidates_a_tampered_result(tmp_path):
    plan = _write(tmp_path, "plan.json", GOOD_PLAN)
    out = tmp_path / "r.json"
    assert runner.invoke(app, ["solve", "bay-reverse-01", str(plan), "--out", str(out)]).exit_code == 0
    data = json.loads(out.read_text())
    k = len(data["trajectory"]["y"]) // 2
    data["trajectory"]["y"][k] -= 3.0  # into the parked cars; the file still says "success": true
    bad = _write(tmp_path, "bad.json", data)
    res = runner.invoke(app, ["simulate", "bay-reverse-01", str(bad)])
    assert res.exit_code == 1 and "INVALID" in res.output
    data["trajectory"]["y"][k] = "1.0"  # a string in an array is not converted silently
    res = runner.invoke(app, ["validate", "bay-reverse-01", str(_write(tmp_path, "str.json", data))])
    assert res.exit_code == 2 and "every entry must be a number" in res.output
