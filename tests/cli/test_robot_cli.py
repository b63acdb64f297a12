"""The robot end to end through the CLI: plan robot-partition (validated, reverse then forward,
in-place rotations, picture), simulate it, and a baseline that does not support the robot."""

import json

from typer.testing import CliRunner

from parkmind.cli.main import app

runner = CliRunner()


def test_plan_and_simulate_robot_partition(tmp_path):
    out, png, sim = tmp_path / "r.json", tmp_path / "r.png", tmp_path / "sim.json"
    res = runner.invoke(app, ["plan", "robot-partition", "--out", str(out), "--png", str(png), "--budget", "600"])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["success"] and data["trajectory"]["kinematics"] == "diffdrive"
    modes = [s["mode"] for s in data["plan"]["segments"]]
    assert modes[0] == "reverse" and "forward" in modes[1:]
    assert data["metrics"]["gear_shifts"] == 1 and data["metrics"]["in_place_rotation_deg"] > 30.0
    assert png.stat().st_size > 10_000
    res = runner.invoke(app, ["simulate", "robot-partition", str(out), "--out", str(sim)])
    assert res.exit_code == 0, res.output
    assert json.loads(sim.read_text())["collision"] is None


def test_baseline_refuses_the_robot_with_exit_2(tmp_path):
    res = runner.invoke(app, ["plan", "robot-dock-01", "--planner", "ha-ocp", "--out", str(tmp_path / "x.json")])
    assert res.exit_code == 2
    assert "does not support vehicle 'diffdrive'" in res.output and "Traceback" not in res.output
