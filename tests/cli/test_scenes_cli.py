"""`parkmind scenes ...` through typer's CliRunner, plus `python -m parkmind`."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from matplotlib.image import imread
from typer.testing import CliRunner

from parkmind.cli.main import app
from parkmind.io import load_scene
from parkmind.scene.builtin import builtin_names, builtin_scene

runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args), env={"COLUMNS": "200"})


def assert_user_error(result, *needles: str):
    """Exit code 2, one `error: ...` line on stderr, no traceback."""
    assert result.exit_code == 2, (result.exit_code, result.output, result.stderr)
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert "Traceback" not in result.output + result.stderr
    assert result.exception is None or isinstance(result.exception, SystemExit)
    for needle in needles:
        assert needle in lines[0], lines[0]


def test_list_shows_every_builtin_scene():
    result = run("scenes", "list")
    assert result.exit_code == 0, result.output
    names = builtin_names()
    assert len(names) >= 38
    for name in names:
        assert name in result.stdout
    assert f"{len(names)} built-in scenes" in result.stdout


def test_list_family_filter():
    scene = builtin_scene("bay-reverse-01")
    result = run("scenes", "list", "--family", scene.family)
    assert result.exit_code == 0 and "bay-reverse-01" in result.stdout
    others = [n for n in builtin_names() if builtin_scene(n).family != scene.family]
    assert all(n not in result.stdout for n in others)
    assert run("scenes", "list", "--family", "no-such-family").exit_code == 2


def test_show_prints_summary_and_writes_png_and_json(tmp_path):
    png, js = tmp_path / "s.png", tmp_path / "s.json"
    result = run("scenes", "show", "bay-reverse-01", "--png", str(png), "--json", str(js))
    assert result.exit_code == 0, result.output
    out = result.stdout
    for key in ("name", "family", "vehicle", "workspace", "obstacles", "start", "goal", "clearance", "rho"):
        assert key in out
    assert "bay-reverse-01" in out
    assert max(imread(png).shape[:2]) == 768
    doc = json.loads(js.read_text())
    scene = builtin_scene("bay-reverse-01")
    assert doc["name"] == scene.name and doc["obstacle_count"] == len(scene.obstacles)
    assert doc["start"]["world"] == pytest.approx(scene.to_world(scene.start).as_list())
    assert 0.0 <= doc["goal"]["rho_m"] <= doc["rho_cap_m"]
    assert doc["scene"]["name"] == scene.name and len(doc["scene"]["obstacles"]) == len(scene.obstacles)
    assert f"{doc['start']['clearance_m']:+.3f} m" in out


def test_show_a_json_file_roundtrip(tmp_path):
    result = run("scenes", "export", str(tmp_path / "suite"))
    path = tmp_path / "suite" / "bay-reverse-01.json"
    result = run("scenes", "show", str(path))
    assert result.exit_code == 0, result.output
    assert "bay-reverse-01" in result.stdout


def test_export_writes_files_that_load_back(tmp_path):
    out = tmp_path / "a" / "b"
    result = run("scenes", "export", str(out))
    assert result.exit_code == 0, result.output
    names = builtin_names()
    files = sorted(out.glob("*.json"))
    assert len(files) == len(names) and f"wrote {len(names)} scenes" in result.stdout
    for name in names[:: max(1, len(names) // 8)]:
        back = load_scene(out / f"{name}.json")
        orig = builtin_scene(name)
        assert back.name == orig.name and len(back.obstacles) == len(orig.obstacles)
        assert back.workspace.equals_exact(orig.workspace, 1e-9)
        assert back.goal == orig.goal


def test_missing_file(tmp_path):
    assert_user_error(run("scenes", "show", str(tmp_path / "missing.json")), "missing.json")


def test_malformed_json(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x", "workspace": [[0, 0], [1, 0]', encoding="utf-8")
    assert_user_error(run("scenes", "show", str(bad)), "bad.json")


def test_unknown_builtin_name():
    assert_user_error(run("scenes", "show", "no-such-scene-99"), "no-such-scene-99")


def test_unwritable_outputs(tmp_path):
    assert_user_error(run("scenes", "show", "bay-reverse-01", "--json", str(tmp_path / "nodir" / "x.json")))
    assert_user_error(run("scenes", "show", "bay-reverse-01", "--png", str(tmp_path / "nodir" / "x.png")))
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert_user_error(run("scenes", "export", str(blocker / "sub")))


def test_bad_picture_suffix_is_usage_error(tmp_path):
    result = run("scenes", "show", "bay-reverse-01", "--png", str(tmp_path / "x.bmp"))
    assert result.exit_code == 2 and "Traceback" not in result.output + result.stderr
    assert not (tmp_path / "x.bmp").exists()


def test_no_args_shows_help_and_version():
    result = run()
    assert "scenes" in result.output
    version = run("--version")
    assert version.exit_code == 0 and version.stdout.startswith("parkmind ")


def test_python_dash_m(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "parkmind", "scenes", "show", "no-such-scene-99"],
        capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 2 and result.stderr.startswith("error: ") and "Traceback" not in result.stderr
    ok = subprocess.run([sys.executable, "-m", "parkmind", "scenes", "show", "bay-reverse-01"],
                        capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0 and "bay-reverse-01" in ok.stdout


def test_error_line_is_one_line():
    from parkmind.cli.main import error_line
    from parkmind.errors import SceneFormatError

    assert error_line(SceneFormatError("bad\nvalue", source="a.json")) == "error: a.json: bad; value"
    assert error_line(FileNotFoundError(2, "No such file or directory", "x/y.png")) == (
        "error: x/y.png: No such file or directory"
    )


def test_show_far_scene_prints_world_coordinates(tmp_path):
    from parkmind.io import scene_to_dict

    d = scene_to_dict(builtin_scene("parallel-01"))
    dx, dy = 700_000.0, 5_300_000.0
    d["workspace"] = [[x + dx, y + dy] for x, y in d["workspace"]]
    d["obstacles"] = [[[x + dx, y + dy] for x, y in o] for o in d["obstacles"]]
    for key in ("start", "goal"):
        d[key] = [d[key][0] + dx, d[key][1] + dy, d[key][2]]
    path = tmp_path / "far.json"
    path.write_text(json.dumps(d), encoding="utf-8")
    js = tmp_path / "far-summary.json"
    result = run("scenes", "show", str(path), "--json", str(js))
    assert result.exit_code == 0, result.output
    assert "local origin" in result.stdout
    assert f"x {d['start'][0]:.3f} m, y {d['start'][1]:.3f} m" in result.stdout
    doc = json.loads(js.read_text())
    assert doc["start"]["world"][:2] == pytest.approx(d["start"][:2], abs=1e-6)
    run("scenes", "show", "parallel-01", "--json", str(tmp_path / "near.json"))
    ref = json.loads((tmp_path / "near.json").read_text())
    for key in ("start", "goal"):  # clearances do not depend on the frame
        assert doc[key]["clearance_m"] == pytest.approx(ref[key]["clearance_m"], abs=1e-6)
        assert doc[key]["rho_m"] == pytest.approx(ref[key]["rho_m"], abs=1e-6)


@pytest.mark.parametrize("size", ["100000000", "8193", "127"])
def test_show_size_beyond_the_picture_limits_exits_2(tmp_path, size):
    out = tmp_path / "s.png"
    result = run("scenes", "show", "bay-reverse-01", "--png", str(out), "--size", size)
    assert result.exit_code == 2 and "--size" in result.output and "Traceback" not in result.output
    assert not out.exists()
