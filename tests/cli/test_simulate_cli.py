"""`parkmind simulate` and `parkmind plan --simulate`: exit codes 0 / 1 / 2 and the files written."""

from __future__ import annotations

import json

import pytest
from PIL import Image
from typer.testing import CliRunner

from parkmind.cli.main import app

runner = CliRunner()
GOOD_PLAN = {"segments": [
    {"anchor": [6.0, 3.5, 0.5], "mode": "forward", "rationale": "pull past the bay"},
    {"anchor": [0.0, -3.8, 1.5707963267948966], "mode": "reverse", "rationale": "reverse into the bay"},
]}


def _write(path, data):
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return path


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """A validated result of bay-reverse-01 from `parkmind solve` (as a dict and its file)."""
    d = tmp_path_factory.mktemp("solved")
    out = d / "r.json"
    res = runner.invoke(app, ["solve", "bay-reverse-01", str(_write(d / "plan.json", GOOD_PLAN)), "--out", str(out)])
    assert res.exit_code == 0, res.output
    return json.loads(out.read_text()), out


def test_simulate_validated_result_succeeds_and_writes_json_gif_png(solved, tmp_path):
    _, result = solved
    sim, gif, png = tmp_path / "sim.json", tmp_path / "run.gif", tmp_path / "run.png"
    res = runner.invoke(app, ["simulate", "bay-reverse-01", str(result), "--out", str(sim), "--gif", str(gif),
                              "--png", str(png), "--max-frames", "10"])
    assert res.exit_code == 0, res.output
    assert "closed loop: reached" in res.output and "OK: closed-loop success" in res.output
    assert "tracking: lateral max" in res.output and "final error" in res.output
    data = json.loads(sim.read_text())
    assert data["success"] is True and data["status"] == "reached" and data["plan_validated"] is True
    assert data["collision"] is None and data["final_position_error"] < 0.05
    assert data["scene"] == "bay-reverse-01" and data["controller"]["dt"] == 0.05
    assert len(data["trajectory"]["x"]) == len(data["lateral_error"]) > 100
    assert Image.open(gif).n_frames == 10 and png.stat().st_size > 10_000


def test_tampered_trajectory_through_a_parked_car_exits_1_with_the_collision(solved, tmp_path):
    data, _ = solved
    data = json.loads(json.dumps(data))
    data["trajectory"]["x"] = [x + 1.5 for x in data["trajectory"]["x"]]  # the bay of parked car 2
    sim = tmp_path / "sim.json"
    res = runner.invoke(app, ["simulate", "bay-reverse-01", str(_write(tmp_path / "bad.json", data)),
                              "--out", str(sim)])
    assert res.exit_code == 1, res.output
    assert "collision: obstacle 2" in res.output and "FAILED: closed loop collision" in res.output
    out = json.loads(sim.read_text())
    assert out["success"] is False and out["status"] == "collision"
    assert out["collision"]["obstacle"] == 2 and out["collision"]["depth"] >= 0.0


def test_unvalidated_result_is_executed_but_never_a_success(solved, tmp_path):
    data, _ = solved
    data = dict(data, success=False)
    res = runner.invoke(app, ["simulate", "bay-reverse-01", str(_write(tmp_path / "r.json", data))])
    assert res.exit_code == 1, res.output
    assert "closed loop: reached" in res.output and "plan was not validated" in res.output


def test_result_without_trajectory_exits_1(solved, tmp_path):
    data, _ = solved
    data = dict(data, success=False, trajectory=None, message="segment 0: infeasible")
    res = runner.invoke(app, ["simulate", "bay-reverse-01", str(_write(tmp_path / "r.json", data))])
    assert res.exit_code == 1 and "nothing to execute" in res.output and "infeasible" in res.output


def test_malformed_results_exit_2_with_one_line(solved, tmp_path):
    data, _ = solved
    traj = data["trajectory"]
    cases = {
        "broken.json": '{"success": true, "trajectory": {',
        "list.json": [1, 2, 3],
        "nosuccess.json": {k: v for k, v in data.items() if k != "success"},
        "noarrays.json": dict(data, trajectory={"t": traj["t"]}),
        "nan.json": dict(data, trajectory=dict(traj, x=[None] + traj["x"][1:])),
        "shape.json": dict(data, trajectory=dict(traj, y=traj["y"][:-3])),
        "noplan.json": {k: v for k, v in data.items() if k != "plan"},
    }
    for name, content in cases.items():
        res = runner.invoke(app, ["simulate", "bay-reverse-01", str(_write(tmp_path / name, content))])
        assert res.exit_code == 2, (name, res.output)
        assert res.output.startswith("error:") and res.output.strip().count("\n") == 0, (name, res.output)
    res = runner.invoke(app, ["simulate", "bay-reverse-01", str(tmp_path / "missing.json")])
    assert res.exit_code == 2 and "no such file" in res.output
    res = runner.invoke(app, ["simulate", "bay-reverse-01", str(solved[1]), "--gif", str(tmp_path / "x.mp4")])
    assert res.exit_code == 2 and ".gif" in res.output


def test_plan_simulate_adds_the_run_and_exit_code_needs_both(tmp_path):
    out = tmp_path / "p.json"
    res = runner.invoke(app, ["plan", "bay-reverse-01", "--simulate", "--out", str(out)])
    data = json.loads(out.read_text())
    sim = data["simulation"]
    assert sim is not None and sim["plan_validated"] is data["success"]
    assert sim["status"] in ("reached", "collision", "boundary", "timeout", "goal_missed")
    assert f"closed loop: {sim['status']}" in res.output
    assert res.exit_code == (0 if data["success"] and sim["success"] else 1), res.output


def test_plan_gif_needs_simulate(tmp_path):
    res = runner.invoke(app, ["plan", "bay-reverse-01", "--gif", str(tmp_path / "a.gif")])
    assert res.exit_code == 2 and "--simulate" in res.output


def test_disturbance_options_are_applied_and_recorded(solved, tmp_path):
    _, result = solved
    sim = tmp_path / "sim.json"
    res = runner.invoke(app, ["simulate", "bay-reverse-01", str(result), "--initial-offset", "0", "0.2", "0",
                              "--steering-bias", "0.05", "--out", str(sim)])
    assert res.exit_code in (0, 1), res.output
    data = json.loads(sim.read_text())
    assert data["disturbances"]["initial_offset"] == [0.0, 0.2, 0.0] and data["disturbances"]["steering_bias"] == 0.05
    assert abs(data["lateral_error"][0]) == pytest.approx(0.2, abs=1e-6) and data["max_lateral_error"] >= 0.2 - 1e-6
