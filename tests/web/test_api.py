"""Every endpoint of the web API with good and malformed input (docs/web.md): bad input is a 4xx
with the CLI's message, never a 500; results are the CLI's result JSON."""

from __future__ import annotations

import copy
import io
import json

import pytest
from typer.testing import CliRunner

from parkmind.cli.main import app
from parkmind.decision.registry import DECIDERS
from parkmind.geometry.summary import scene_summary
from parkmind.io import scene_to_dict
from parkmind.planning.registry import PLANNERS
from parkmind.scene.builtin import builtin_names, builtin_scene
from parkmind.scene.vehicle import PRESETS

runner = CliRunner()
FAST = {"planner": "hybrid-astar", "budget": 30}  # a fast planner for the endpoint mechanics


def _error(answer, status: int) -> str:
    assert answer.status == status, (answer.status, answer.body[:400])
    body = answer.json()
    assert isinstance(body["error"], str) and body["error"] and "Traceback" not in body["error"]
    return body["error"]


# -- catalog ------------------------------------------------------------------------------------------
def test_health_and_options_come_from_the_library(web):
    health = web.get("/api/health").json()
    assert health["ok"] is True and health["workers"] == 2
    options = web.get("/api/options").json()
    assert options["planners"] == list(PLANNERS)
    assert [d["name"] for d in options["deciders"]] == list(DECIDERS)
    assert set(options["vehicles"]) == set(PRESETS)
    assert options["vehicles"]["sedan"]["length"] == PRESETS["sedan"].length
    assert options["defaults"]["budget"] == 60.0 and options["defaults"]["attempts"] == 3
    assert options["default_scene"] in builtin_names()
    assert options["knowledge"] == ["shipped", "empty"] and options["defaults"]["knowledge"] == "shipped"


def test_scene_list_and_scenes(web):
    listing = web.get("/api/scenes").json()
    assert [s["name"] for s in listing["builtin"]] == builtin_names()
    assert listing["tpcap"] == ["Case1"]  # notes.txt is not a case
    answer = web.get("/api/scenes/builtin/garage-02").json()
    scene = builtin_scene("garage-02")
    assert answer["scene"] == json.loads(json.dumps(scene_to_dict(scene)))
    expected = json.loads(json.dumps(scene_summary(scene)))
    assert answer["summary"] == {**expected, "source": None}  # a scene JSON object has no file
    case = web.get("/api/scenes/tpcap/Case1").json()
    assert case["scene"]["family"] == "tpcap" and case["scene"]["name"] == "Case1"
    assert case["scene"]["vehicle"] == "tpcap" and len(case["scene"]["obstacles"]) == 1


@pytest.mark.parametrize("path", ["/api/scenes/builtin/no-such-scene", "/api/scenes/tpcap/notes", "/api/scenes/tpcap/Case99"])
def test_unknown_scenes_are_404_with_the_known_names(web, path):
    message = _error(web.get(path), 404)
    assert "known:" in message


# -- scene checks -------------------------------------------------------------------------------------
def test_validate_accepts_a_good_scene(web, bay):
    answer = web.post("/api/scenes/validate", {"scene": bay})
    assert answer.status == 200
    body = answer.json()
    assert body["ok"] is True and body["scene"]["name"] == "bay-reverse-01"
    assert body["summary"]["goal"]["clearance_m"] == pytest.approx(0.3, abs=1e-6)


def test_a_goal_in_an_obstacle_gets_the_cli_message_and_what_it_hits(web, bay, tmp_path):
    scene = copy.deepcopy(bay)
    x0, y0 = scene["obstacles"][1][0]
    scene["goal"] = [x0 + 0.5, y0 + 2.0, 1.5707963267948966]
    message = _error(web.post("/api/scenes/validate", {"scene": scene}), 422)
    # the CLI says the same, after the file name
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(scene), encoding="utf-8")
    res = runner.invoke(app, ["scenes", "show", str(path)])
    assert res.exit_code == 2
    assert res.output.strip() == f"error: {path}: {message}"
    body = web.post("/api/scenes/validate", {"scene": scene}).json()
    assert body["type"] == "CollisionError" and "goal pose" in message and "obstacles[1]" in message
    assert body["poses"]["goal"]["problems"] and not body["poses"]["start"]["problems"]
    assert body["poses"]["goal"]["clearance_kind"] == "obstacle" and body["poses"]["goal"]["clearance_index"] == 1
    assert body["poses"]["goal"]["clearance_m"] < 0
    assert body["scene"]["goal"] == pytest.approx(scene["goal"])


BAD_SCENES = [
    ("start", [float("nan"), 0.0, 0.0], "finite"),
    ("start", [1.0, 2.0], "field 'start[2]': missing entry 2"),
    ("vehicle", "bus", "unknown vehicle preset 'bus'"),
    ("workspace", [[0, 0], [1, 1]], "workspace"),
    ("obstacles", [[[0, 0], [4, 4], [4, 0], [0, 4]]], "not a simple polygon"),
    ("colour", "red", "unknown field"),
    ("name", "", "must not be empty"),
]


@pytest.mark.parametrize(("key", "value", "expected"), BAD_SCENES)
def test_malformed_scenes_are_422_with_the_field(web, bay, key, value, expected):
    scene = dict(bay, **{key: value})
    message = _error(web.post("/api/scenes/validate", {"scene": scene}), 422)
    assert expected in message


def test_request_bodies_that_are_not_json_objects(web, bay):
    assert "invalid JSON at line 1" in _error(web.post("/api/scenes/validate", raw=b'{"scene": '), 400)
    assert "JSON object" in _error(web.post("/api/scenes/validate", raw=b"[1, 2]"), 400)
    assert "UTF-8" in _error(web.post("/api/scenes/validate", raw=b'{"scene": "\xff"}'), 400)
    assert "application/json" in _error(web.post("/api/scenes/validate", raw=b"{}", content_type="text/plain"), 415)
    assert "'scene' is required" in _error(web.post("/api/scenes/validate", {}), 422)
    assert "unknown request field" in _error(web.post("/api/scenes/validate", {"scene": bay, "x": 1}), 422)
    assert "top level must be a JSON object" in _error(web.post("/api/scenes/validate", {"scene": [1]}), 422)


def test_parse_uploads_json_and_tpcap(web, bay, tmp_path):
    text = json.dumps(bay)
    assert web.post("/api/scenes/parse", {"filename": "bay.json", "text": text}).json()["scene"] == bay
    case = web.post("/api/scenes/parse", {"filename": "C7.CSV", "text": "0,0,0,12,0,0,0\n"}).json()["scene"]
    assert case["name"] == "C7" and case["family"] == "tpcap" and case["obstacles"] == []


def test_parse_errors_name_the_file_like_the_cli(web, bay, tmp_path):
    bad = '{"name": "x",\n "workspace": [[0,0],[1,0],[1,1]] oops}'
    path = tmp_path / "broken.json"
    path.write_text(bad, encoding="utf-8")
    cli = runner.invoke(app, ["scenes", "show", str(path)]).output.strip()
    message = _error(web.post("/api/scenes/parse", {"filename": "broken.json", "text": bad}), 422)
    assert message == "broken.json: " + cli.split(": ", 2)[2]  # same message, the upload's name instead of the path
    assert "line 2" in message
    assert "vertex_counts" in _error(web.post("/api/scenes/parse", {"filename": "c.csv", "text": "0,0,0,9,0,0,1,2,1,1,2,2"}), 422)
    assert "unknown scene file type '.txt'" in _error(web.post("/api/scenes/parse", {"filename": "a.txt", "text": "x"}), 422)
    assert "must be strings" in _error(web.post("/api/scenes/parse", {"filename": 3, "text": "x"}), 422)
    # poses in collision: the message, and the scene to fix in the editor
    scene = copy.deepcopy(bay)
    scene["start"] = scene["goal"][:2] + [0.0]
    body = web.post("/api/scenes/parse", {"filename": "c.json", "text": json.dumps(scene)})
    assert body.status == 422 and body.json()["type"] == "CollisionError" and body.json()["scene"]["name"] == bay["name"]
    assert body.json()["error"].startswith("c.json: start pose")


# -- planning runs ------------------------------------------------------------------------------------
def test_plan_answers_a_run_whose_result_is_the_cli_result(web, bay, tmp_path):
    answer = web.post("/api/plan", {"scene": bay, "options": FAST})
    assert answer.status == 202
    run = answer.json()
    assert answer.headers["location"] == f"/api/runs/{run['id']}" and run["state"] in ("queued", "running")
    assert run["options"]["planner"] == "hybrid-astar" and run["links"]["result"] == f"/api/runs/{run['id']}/result"
    text = web.get(f"/api/runs/{run['id']}/result?wait=120").body.decode()
    info = web.wait(run["id"])
    assert info["state"] == "done" and info["success"] is True and info["has_result"] and not info["has_transcript"]
    data = json.loads(text)
    assert data["planner"] == "hybrid-astar" and data["success"] is True and "simulation" not in data
    # the file validates with the CLI, against the scene the run was planned on
    (tmp_path / "result.json").write_text(text, encoding="utf-8")
    scene_text = web.get(f"/api/runs/{run['id']}/scene").body.decode()
    (tmp_path / "scene.json").write_text(scene_text, encoding="utf-8")
    res = runner.invoke(app, ["simulate", str(tmp_path / "scene.json"), str(tmp_path / "result.json")])
    assert res.exit_code == 0, res.output
    # events: polled and streamed
    events = web.get(f"/api/runs/{run['id']}?since=0").json()["events"]
    assert [e["event"] for e in events] == ["planning", "planned", "finished"]
    assert [e["seq"] for e in events] == [0, 1, 2]
    assert web.get(f"/api/runs/{run['id']}?since=2").json()["events"] == events[2:]
    stream = web.get(f"/api/runs/{run['id']}/events")
    assert stream.status == 200 and stream.headers["content-type"].startswith("text/event-stream")
    frames = [f for f in stream.body.decode().split("\n\n") if f.strip()]
    assert [json.loads(f.split("data: ", 1)[1])["event"] for f in frames] == ["planning", "planned", "finished"]
    resumed = web.get(f"/api/runs/{run['id']}/events", headers={"Last-Event-ID": "1"}).body.decode()
    assert resumed.count("data: ") == 1 and '"finished"' in resumed
    assert run["id"] in [r["id"] for r in web.get("/api/runs").json()["runs"]]
    assert "only openai runs" in _error(web.get(f"/api/runs/{run['id']}/transcript"), 404)


BAD_OPTIONS = [
    ({"planner": "rrt"}, "unknown planner 'rrt'; choose one of se-llm-ocp"),
    ({"budget": -1}, "planning budget must be a finite number of seconds > 0"),
    ({"budget": "60"}, "planning budget must be a finite number"),
    ({"attempts": 0}, "attempts must be an integer >= 1"),
    ({"simulate": "yes"}, "simulate must be true or false"),
    ({"decider": "oracle"}, "unknown decider 'oracle'"),
    ({"decider": "openai"}, "--decider openai needs --base-url"),
    ({"decider": "openai", "base_url": "ftp://x", "model": "m"}, "base_url must be an http(s) URL"),
    ({"decider": "replay"}, "--decider replay needs --transcript"),
    ({"record": "/tmp/x.jsonl"}, "is a file of the server"),
    ({"speed": 3}, "unknown plan option(s) ['speed']"),
    ({"knowledge": "/etc/passwd"}, "knowledge must be one of shipped, empty"),
]


@pytest.mark.parametrize(("options", "expected"), BAD_OPTIONS)
def test_bad_plan_options_are_422_and_start_nothing(web, bay, options, expected):
    before = len(web.get("/api/runs").json()["runs"])
    assert expected in _error(web.post("/api/plan", {"scene": bay, "options": options}), 422)
    assert len(web.get("/api/runs").json()["runs"]) == before


def test_plan_rejects_a_scene_in_collision_and_bad_requests(web, bay):
    scene = copy.deepcopy(bay)
    scene["goal"] = [scene["obstacles"][0][0][0] + 0.4, scene["obstacles"][0][0][1] + 1.0, 0.0]
    body = web.post("/api/plan", {"scene": scene, "options": FAST})
    assert "is not collision-free" in _error(body, 422) and body.json()["type"] == "CollisionError"
    assert "'options' must be a JSON object" in _error(web.post("/api/plan", {"scene": bay, "options": [1]}), 422)
    assert "'scene' is required" in _error(web.post("/api/plan", {"options": FAST}), 422)
    assert "'transcript' must be the text" in _error(web.post("/api/plan", {"scene": bay, "transcript": 5}), 422)
    garbage = web.post("/api/plan", {"scene": bay, "options": {"decider": "replay"}, "transcript": "not json\n"})
    assert _error(garbage, 422)


def test_runs_that_do_not_exist(web):
    for path in ("/api/runs/abc", "/api/runs/000000000000", "/api/runs/000000000000/result",
                 "/api/runs/000000000000/events", "/api/runs/../etc/passwd"):
        assert _error(web.get(path), 404)
    assert _error(web.post("/api/runs/000000000000/cancel"), 404)
    assert "'wait'" in _error(web.get("/api/runs/000000000000/result?wait=abc"), 422)
    assert "'wait'" in _error(web.get("/api/runs/000000000000/result?wait=-1"), 422)
    assert "'limit'" in _error(web.get("/api/runs?limit=0"), 422)


def test_cancel_a_long_run(web, bay):
    # the geometric decider on a hard scene with a long budget: cancelled while it works
    scene = web.get("/api/scenes/builtin/clutter-05").json()["scene"]
    run = web.post("/api/plan", {"scene": scene, "options": {"budget": 300, "simulate": True}}).json()
    early = web.get(f"/api/runs/{run['id']}/result")
    assert "has no result yet" in _error(early, 409) and early.json()["state"] in ("queued", "running")
    assert _error(web.post(f"/api/runs/{run['id']}/cancel", raw=b"", content_type="text/plain"), 415)  # no form can cancel
    cancelled = web.post(f"/api/runs/{run['id']}/cancel").json()
    assert cancelled["id"] == run["id"]
    info = web.wait(run["id"], timeout=30)
    assert info["state"] == "cancelled" and info["error"] in ("cancelled by the user", "cancelled before it started")
    assert "ended without a result" in _error(web.get(f"/api/runs/{run['id']}/result"), 409)
    assert web.post(f"/api/runs/{run['id']}/cancel").json()["state"] == "cancelled"  # cancelling again changes nothing
    events = web.get(f"/api/runs/{run['id']}?since=0").json()["events"]
    assert events[-1]["event"] == "finished" and events[-1]["state"] == "cancelled"


# -- pictures -------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fast_result(web, bay) -> dict:
    run = web.post("/api/plan", {"scene": bay, "options": FAST}).json()
    return web.get(f"/api/runs/{run['id']}/result?wait=120").json()


def test_render_png_and_gif(web, bay, fast_result):
    png = web.post("/api/render/png", {"scene": bay, "result": fast_result})
    assert png.status == 200 and png.headers["content-type"] == "image/png" and png.body[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(png.body) > 20_000
    gif = web.post("/api/render/gif", {"scene": bay, "result": fast_result})
    assert gif.status == 200 and gif.headers["content-type"] == "image/gif" and gif.body[:6] == b"GIF89a"
    assert 'filename="bay-reverse-01.gif"' in gif.headers["content-disposition"]


def test_render_sizes_are_fixed_and_within_the_limits(web, bay, fast_result):
    from PIL import Image

    from parkmind.viz.limits import MAX_FIGURE_PIXELS, MAX_SIZE_PX
    from parkmind.web.render import GIF_MAX_FRAMES

    png = Image.open(io.BytesIO(web.post("/api/render/png", {"scene": bay, "result": fast_result}).body))
    assert max(png.size) <= MAX_SIZE_PX and png.size[0] * png.size[1] <= MAX_FIGURE_PIXELS
    gif = Image.open(io.BytesIO(web.post("/api/render/gif", {"scene": bay, "result": fast_result}).body))
    assert 2 <= gif.n_frames <= GIF_MAX_FRAMES and max(gif.size) <= MAX_SIZE_PX
    for extra in ({"size": 10**8}, {"dpi": 10**4}, {"frames": 10**6}):  # no size knobs: a request cannot ask for more
        body = {"scene": bay, "result": fast_result, **extra}
        assert "unknown request field" in _error(web.post("/api/render/png", body), 422)
        assert "unknown request field" in _error(web.post("/api/render/gif", body), 422)


def test_render_bad_input(web, bay, fast_result):
    no_traj = dict(fast_result, trajectory=None)
    assert "trajectory" in _error(web.post("/api/render/png", {"scene": bay, "result": no_traj}), 422)
    assert "nothing to execute" in _error(web.post("/api/render/gif", {"scene": bay, "result": no_traj}), 422)
    broken = copy.deepcopy(fast_result)
    broken["trajectory"]["x"] = broken["trajectory"]["x"][:3]
    assert "trajectory" in _error(web.post("/api/render/gif", {"scene": bay, "result": broken}), 422)
    assert "'result' must be a result JSON object" in _error(web.post("/api/render/png", {"scene": bay, "result": 3}), 422)
    assert "'result' is required" in _error(web.post("/api/render/png", {"scene": bay}), 422)
    assert _error(web.post("/api/render/png", {"scene": {"name": "x"}, "result": fast_result}), 422)


# -- the rest -------------------------------------------------------------------------------------------
def test_unknown_endpoints_methods_and_hosts(web):
    assert "no such page or endpoint" in _error(web.get("/api/nothing"), 404)
    assert "GET is not allowed" in _error(web.get("/api/plan"), 405)
    page = web.get("/")
    assert page.status == 200 and b'src="/static/js/main.js"' in page.body
    assert web.get("/static/js/main.js").status == 200
    # the DNS-rebinding guard: only loopback host names
    assert web.get("/api/health", headers={"Host": "evil.example"}).status == 400


def test_a_too_large_body_is_413(small_web, bay):
    body = {"scene": bay, "pad": "x" * 5000}
    assert "larger than the limit of 4000 bytes" in _error(small_web.post("/api/scenes/validate", body), 413)
    assert small_web.post("/api/scenes/validate", {"scene": bay}).status == 200
