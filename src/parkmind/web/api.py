"""The HTTP endpoints under ``/api`` (documented in docs/web.md).

Every handler parses, calls the library and answers JSON (or a picture). Bad input never becomes
a 500: a body that is not a JSON object is 400, a :class:`~parkmind.errors.ParkmindError`
(malformed scene, pose in collision, unknown option, ...) is 422 with the CLI's one-line message
(:func:`parkmind.errors.error_text`), an unknown scene or run is 404, a result asked for before it
exists is 409, a too large body 413, a POST that is not ``application/json`` 415. Errors answer
``{"error": message, "type": exception class, ...}``.
"""

from __future__ import annotations

import asyncio
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import JSONResponse, Response, StreamingResponse
from starlette.routing import Route

from parkmind import __version__, jsonio
from parkmind.decision.registry import DECIDERS, decider_flag, make_decider
from parkmind.errors import CollisionError, ConfigError, ParkmindError, SceneFormatError, UnknownPresetError, error_text
from parkmind.geometry.summary import pose_summary, scene_summary
from parkmind.io import parse_tpcap, scene_from_dict, scene_from_json, scene_to_dict
from parkmind.planning.request import PlanRequest
from parkmind.web import catalog, render
from parkmind.web.runs import FINAL_STATES, RunManager, UnknownRun

MAX_WAIT = 600.0  # [s] longest ?wait= of GET /api/runs/{id}/result
POLL = 0.2  # [s] how often a waiting request or an event stream looks for news
KEEP_ALIVE = 15.0  # [s] an idle event stream sends a comment this often


class ApiError(Exception):
    """An HTTP error answer: ``status`` and ``{"error": message, **extra}``."""

    def __init__(self, status: int, message: str, **extra: Any):
        super().__init__(message)
        self.status = status
        self.message = message
        self.extra = extra


@dataclass
class ApiState:
    """What the handlers share: the run manager and the settings of ``parkmind serve``."""

    runs: RunManager
    tpcap_dir: Path | None
    max_body: int  # [bytes]
    knowledge: list[str]  # knowledge bases runs may use, the default first (catalog.knowledge_choices)


def error_response(status: int, message: str, **extra: Any) -> JSONResponse:
    return JSONResponse({"error": message, **extra}, status_code=status)


def domain_error(exc: ParkmindError, status: int = 422) -> ApiError:
    """The answer for a domain error: its one-line message, class name and field (if any)."""
    extra: dict[str, Any] = {"type": type(exc).__name__}
    if isinstance(exc, SceneFormatError) and exc.field:
        extra["field"] = exc.field
    return ApiError(status, error_text(exc), **extra)


# -- request helpers ---------------------------------------------------------------------------------
def _state(request: Request) -> ApiState:
    return request.app.state.api


async def _json_body(request: Request) -> dict:
    """The request's JSON object (400 if it is none, 413 if too large, 415 if not JSON)."""
    ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if ctype != "application/json":
        raise ApiError(415, f"send the request body as JSON with 'Content-Type: application/json' (got {ctype or 'none'!r})")
    limit = _state(request).max_body
    length = request.headers.get("content-length")
    if length is not None and length.isdigit() and int(length) > limit:
        raise ApiError(413, f"request body of {int(length)} bytes is larger than the limit of {limit} bytes")
    body = await request.body()
    if len(body) > limit:
        raise ApiError(413, f"request body of {len(body)} bytes is larger than the limit of {limit} bytes")
    try:
        data = jsonio.loads(body.decode("utf-8-sig"), nonfinite=True)  # the scene check names a non-finite field
    except UnicodeDecodeError:
        raise ApiError(400, "request body is not UTF-8 text") from None
    except jsonio.JsonInputError as exc:
        raise ApiError(400, f"request body: {exc.detail}") from None
    if not isinstance(data, dict):
        raise ApiError(400, "request body must be a JSON object")
    return data


def _fields(data: dict, required: tuple[str, ...], optional: tuple[str, ...] = ()) -> None:
    unknown = sorted(set(data) - set(required) - set(optional))
    if unknown:
        raise ApiError(422, f"unknown request field(s) {unknown}; allowed: {', '.join(required + optional)}",
                       type="ConfigError")
    missing = [k for k in required if k not in data]
    if missing:
        raise ApiError(422, f"request field {missing[0]!r} is required", type="ConfigError")


def _number_param(request: Request, name: str, default: float, *, low: float, high: float) -> float:
    raw = request.query_params.get(name)
    if raw is None:
        return default
    try:
        value = float(raw)
    except ValueError:
        raise ApiError(422, f"query parameter {name!r} must be a number, got {raw!r}", type="ConfigError") from None
    if not (math.isfinite(value) and low <= value <= high):
        raise ApiError(422, f"query parameter {name!r} must lie in [{low:g}, {high:g}], got {raw!r}", type="ConfigError")
    return value


# -- scenes ----------------------------------------------------------------------------------------------
def checked_scene(data: Any, *, source: str | None = None):
    """The :class:`Scene` of a scene JSON object, or an :class:`ApiError` (422) with the CLI's
    message; a start or goal in collision also answers what each pose hits (``poses``: the
    ``scenes show`` pose summary plus ``problems``, the reasons of :meth:`Scene.pose_violations`),
    and the scene itself (``scene``) so the page can show it."""
    try:
        return scene_from_dict(data, source=source)
    except CollisionError as exc:
        scene = scene_from_dict(data, source=source, check=False)  # the geometry is fine, only the poses collide
        poses = {label: {**pose_summary(scene, pose), "problems": scene.pose_violations(pose)}
                 for label, pose in (("start", scene.start), ("goal", scene.goal))}
        raise ApiError(422, error_text(exc), type="CollisionError", poses=poses, scene=scene_to_dict(scene)) from None
    except ParkmindError as exc:
        raise domain_error(exc) from None


def _scene_answer(scene) -> dict:
    return {"scene": scene_to_dict(scene), "summary": scene_summary(scene)}


async def options(request: Request) -> JSONResponse:
    return JSONResponse(catalog.options(_state(request).knowledge))


async def health(request: Request) -> JSONResponse:
    runs = _state(request).runs
    return JSONResponse({"ok": True, "version": __version__, "workers": runs.workers})


async def scenes(request: Request) -> JSONResponse:
    return JSONResponse(await run_in_threadpool(catalog.scene_list, _state(request).tpcap_dir))


async def builtin_scene(request: Request) -> JSONResponse:
    name = request.path_params["name"]
    try:
        data = await run_in_threadpool(catalog.builtin_scene_dict, name)
    except UnknownPresetError as exc:
        raise domain_error(exc, 404) from None
    return JSONResponse(await run_in_threadpool(lambda: _scene_answer(checked_scene(data))))


async def tpcap_scene(request: Request) -> JSONResponse:
    name = request.path_params["name"]
    try:
        data = await run_in_threadpool(catalog.tpcap_scene_dict, _state(request).tpcap_dir, name)
    except UnknownPresetError as exc:
        raise domain_error(exc, 404) from None
    return JSONResponse(await run_in_threadpool(lambda: _scene_answer(checked_scene(data))))


def _parse_upload(filename: str, text: str) -> dict:
    suffix = Path(filename).suffix.lower()
    if suffix == ".json":
        try:
            scene = scene_from_json(text, source=filename)
        except CollisionError:
            # the file is well formed and only a pose collides: answer the poses and the scene, as for an edit
            checked_scene(jsonio.loads(text), source=filename)
            raise  # not reached: checked_scene raised the 422
        except ParkmindError as exc:
            raise domain_error(exc) from None
    elif suffix == ".csv":
        stem = Path(filename).stem or "tpcap"
        try:
            scene = parse_tpcap(text, source=filename, name=stem)
        except ParkmindError as exc:
            raise domain_error(exc) from None
    else:
        raise ApiError(422, f"{filename}: unknown scene file type {suffix or '(no suffix)'!r}; known: .json (scene "
                            "JSON), .csv (TPCAP case CSV)", type="SceneFormatError")
    return _scene_answer(scene)


async def parse_scene(request: Request) -> JSONResponse:
    data = await _json_body(request)
    _fields(data, ("filename", "text"))
    filename, text = data["filename"], data["text"]
    if not isinstance(filename, str) or not filename.strip() or not isinstance(text, str):
        raise ApiError(422, "filename and text must be strings (the file's name and its text)", type="ConfigError")
    return JSONResponse(await run_in_threadpool(_parse_upload, Path(filename).name, text))


async def validate_scene(request: Request) -> JSONResponse:
    data = await _json_body(request)
    _fields(data, ("scene",))
    scene = await run_in_threadpool(checked_scene, data["scene"])
    answer = await run_in_threadpool(_scene_answer, scene)
    return JSONResponse({"ok": True, **answer})


# -- planning runs -----------------------------------------------------------------------------------
def _links(run_id: str) -> dict:
    base = f"/api/runs/{run_id}"
    return {"self": base, "events": f"{base}/events", "result": f"{base}/result", "cancel": f"{base}/cancel",
            "scene": f"{base}/scene", "transcript": f"{base}/transcript"}


def _run_json(info: dict) -> dict:
    return {**info, "links": _links(info["id"])}


def _check_request(options: Any, replay: str | None, knowledge: list[str]) -> PlanRequest:
    """The checked plan options (422 with the CLI's message for bad ones); ``knowledge``: the
    bases a run may use, the default first."""
    if options is not None and not isinstance(options, dict):
        raise ApiError(422, "request field 'options' must be a JSON object of plan options", type="ConfigError")
    options = dict(options or {})
    options.setdefault("knowledge", knowledge[0])
    if options["knowledge"] not in knowledge:
        raise ApiError(422, f"knowledge must be one of {', '.join(knowledge)}, got {options['knowledge']!r}; another "
                            "file must be given to the server: parkmind serve --kb FILE", type="ConfigError")
    for key in ("record", "transcript"):
        if key in options:
            raise ApiError(422, f"plan option {key!r} is a file of the server: an openai run's transcript is written "
                                "to /api/runs/{id}/transcript, a replay's transcript is sent as 'transcript' text "
                                "next to 'options'", type="ConfigError")
    try:
        request = PlanRequest.from_mapping(options)
        if request.planner == "se-llm-ocp" and request.decider not in DECIDERS:
            # no plugin deciders over HTTP: a request must not make the server import a module
            raise ConfigError(f"unknown decider {request.decider!r}; the web app offers {', '.join(DECIDERS)} "
                              "(a decider of your own runs with parkmind plan --decider module:Class)")
        if _replays(request) is False:
            make_decider(request.decider, base_url=request.base_url, model=request.model, image=request.image)
    except ParkmindError as exc:
        raise domain_error(exc) from None
    if _replays(request) and not replay:
        raise ApiError(422, f"--decider {request.decider} needs --transcript FILE (written by --record): send the "
                            "transcript's text as the request field 'transcript'", type="ConfigError")
    return request


def _replays(request: PlanRequest) -> bool | None:
    """Whether the request's decider replays a transcript (None: the planner takes no decider)."""
    if request.planner != "se-llm-ocp":
        return None
    return decider_flag(request.decider, "replays_transcript")


def _check_replay(job_options: dict) -> None:
    """Open a new run's replay transcript as the worker will (422 if it cannot be replayed)."""
    if job_options.get("transcript"):
        try:
            make_decider(job_options.get("decider", "replay"), transcript=job_options["transcript"])
        except ParkmindError as exc:
            raise domain_error(exc) from None


async def plan(request: Request) -> JSONResponse:
    data = await _json_body(request)
    _fields(data, ("scene",), ("options", "transcript"))
    replay = data.get("transcript")
    if replay is not None and not isinstance(replay, str):
        raise ApiError(422, "request field 'transcript' must be the text of a transcript (.jsonl)", type="ConfigError")
    req = _check_request(data.get("options"), replay, _state(request).knowledge)
    scene = await run_in_threadpool(checked_scene, data["scene"])
    runs = _state(request).runs
    options = {k: v for k, v in req.to_dict().items() if k not in ("record", "transcript")}
    replaying = bool(_replays(req))
    try:
        run = await run_in_threadpool(lambda: runs.submit(scene, scene_to_dict(scene), options,
                                                          replay_text=replay if replaying else None,
                                                          check=_check_replay if replaying else None))
    except ParkmindError as exc:
        raise domain_error(exc, 503) from None
    info = runs.info(run.id)
    return JSONResponse(_run_json(info), status_code=202, headers={"Location": f"/api/runs/{run.id}"})


def _run_id(request: Request) -> str:
    return request.path_params["run_id"]


def _unknown_run(run_id: str) -> ApiError:
    return ApiError(404, f"no run {run_id!r}; GET /api/runs lists the runs of this server", type="UnknownRun")


async def list_runs(request: Request) -> JSONResponse:
    limit = int(_number_param(request, "limit", 50, low=1, high=1000))
    runs = await run_in_threadpool(_state(request).runs.list, limit)
    return JSONResponse({"runs": [_run_json(info) for info in runs]})


async def get_run(request: Request) -> JSONResponse:
    run_id = _run_id(request)
    runs = _state(request).runs
    try:
        info = runs.info(run_id)
        answer = _run_json(info)
        if "since" in request.query_params:
            since = int(_number_param(request, "since", 0, low=0, high=1e9))
            answer["events"], _ = runs.events(run_id, since)
    except UnknownRun:
        raise _unknown_run(run_id) from None
    return JSONResponse(answer)


async def run_events(request: Request) -> StreamingResponse:
    """Server-sent events: one ``data:`` line per progress event (``id`` = its ``seq``), ending
    after the ``finished`` event. ``?since=N`` or ``Last-Event-ID`` resumes."""
    run_id = _run_id(request)
    runs = _state(request).runs
    since = int(_number_param(request, "since", 0, low=0, high=1e9))
    last = request.headers.get("last-event-id")
    if last is not None and last.strip().isdigit():
        since = int(last) + 1
    try:
        runs.info(run_id)
    except UnknownRun:
        raise _unknown_run(run_id) from None

    async def stream():
        nonlocal since
        idle = 0.0
        while True:
            events, state = runs.events(run_id, since)
            for event in events:
                yield f"id: {event['seq']}\ndata: {json.dumps(event, allow_nan=False, default=str)}\n\n"
                since = event["seq"] + 1
            if state in FINAL_STATES and not events:
                return
            if events:
                idle = 0.0
            else:
                idle += POLL
                if idle >= KEEP_ALIVE:
                    idle = 0.0
                    yield ": keep-alive\n\n"
            await asyncio.sleep(POLL)

    return StreamingResponse(stream(), media_type="text/event-stream",
                             headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"})


async def run_result(request: Request) -> Response:
    """The result JSON of a finished run, byte for byte what ``parkmind plan --out`` writes."""
    run_id = _run_id(request)
    runs = _state(request).runs
    wait = _number_param(request, "wait", 0.0, low=0.0, high=MAX_WAIT)
    loop = asyncio.get_running_loop()
    deadline = loop.time() + wait
    try:
        while True:
            info = runs.info(run_id)
            if info["state"] in FINAL_STATES or loop.time() >= deadline:
                break
            await asyncio.sleep(POLL)
        text = runs.result_text(run_id)
    except UnknownRun:
        raise _unknown_run(run_id) from None
    if text is None:
        reason = info.get("error") or f"the run is {info['state']}"
        message = (f"run {run_id} has no result yet ({info['state']}); wait with ?wait=SECONDS or follow "
                   f"/api/runs/{run_id}/events" if info["state"] not in FINAL_STATES
                   else f"run {run_id} ended without a result: {reason}")
        raise ApiError(409, message, type="RunNotFinished", state=info["state"])
    return Response(text, media_type="application/json",
                    headers={"Content-Disposition": f'attachment; filename="{info["scene"]}-result.json"'})


async def run_scene(request: Request) -> Response:
    return _run_file(request, "scene.json", "application/json", "-scene.json")


async def run_transcript(request: Request) -> Response:
    return _run_file(request, "transcript.jsonl", "application/x-ndjson", "-transcript.jsonl")


def _run_file(request: Request, name: str, media_type: str, suffix: str) -> Response:
    run_id = _run_id(request)
    runs = _state(request).runs
    try:
        info = runs.info(run_id)
        text = runs.file_text(run_id, name)
    except UnknownRun:
        raise _unknown_run(run_id) from None
    if text is None:
        raise ApiError(404, f"run {run_id} has no {name} (only openai runs record a transcript)", type="NoSuchFile")
    return Response(text, media_type=media_type,
                    headers={"Content-Disposition": f'attachment; filename="{info["scene"]}{suffix}"'})


async def cancel_run(request: Request) -> JSONResponse:
    run_id = _run_id(request)
    _fields(await _json_body(request), ())  # {} as JSON: no cross-site form can cancel a run
    try:
        info = await run_in_threadpool(_state(request).runs.cancel, run_id)
    except UnknownRun:
        raise _unknown_run(run_id) from None
    return JSONResponse(_run_json(info))


# -- pictures ----------------------------------------------------------------------------------------------
async def _scene_and_result(request: Request):
    data = await _json_body(request)
    _fields(data, ("scene", "result"))
    if not isinstance(data["result"], dict):
        raise ApiError(422, "request field 'result' must be a result JSON object (GET /api/runs/{id}/result)",
                       type="SceneFormatError")
    scene = await run_in_threadpool(checked_scene, data["scene"])
    return scene, data["result"]


async def _picture(request: Request, draw, media_type: str, suffix: str) -> Response:
    scene, result = await _scene_and_result(request)
    try:
        content = await run_in_threadpool(draw, scene, result)
    except ParkmindError as exc:
        raise domain_error(exc) from None
    return Response(content, media_type=media_type,
                    headers={"Content-Disposition": f'attachment; filename="{scene.name}{suffix}"'})


async def render_png(request: Request) -> Response:
    return await _picture(request, render.trajectory_png, "image/png", ".png")


async def render_gif(request: Request) -> Response:
    return await _picture(request, render.simulation_gif, "image/gif", ".gif")


routes = [
    Route("/api/health", health, methods=["GET"]),
    Route("/api/options", options, methods=["GET"]),
    Route("/api/scenes", scenes, methods=["GET"]),
    Route("/api/scenes/builtin/{name}", builtin_scene, methods=["GET"]),
    Route("/api/scenes/tpcap/{name}", tpcap_scene, methods=["GET"]),
    Route("/api/scenes/parse", parse_scene, methods=["POST"]),
    Route("/api/scenes/validate", validate_scene, methods=["POST"]),
    Route("/api/plan", plan, methods=["POST"]),
    Route("/api/runs", list_runs, methods=["GET"]),
    Route("/api/runs/{run_id}", get_run, methods=["GET"]),
    Route("/api/runs/{run_id}/events", run_events, methods=["GET"]),
    Route("/api/runs/{run_id}/result", run_result, methods=["GET"]),
    Route("/api/runs/{run_id}/scene", run_scene, methods=["GET"]),
    Route("/api/runs/{run_id}/transcript", run_transcript, methods=["GET"]),
    Route("/api/runs/{run_id}/cancel", cancel_run, methods=["POST"]),
    Route("/api/render/png", render_png, methods=["POST"]),
    Route("/api/render/gif", render_gif, methods=["POST"]),
]
