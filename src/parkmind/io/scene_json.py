"""Scene JSON files: one object per scene, in WORLD coordinates (metres, radians).

::

    {"name": "bay-reverse", "family": "bay", "description": "...",
     "vehicle": "sedan",
     "workspace": [[x, y], ...],
     "obstacles": [[[x, y], ...], ...],
     "start": [x, y, theta], "goal": [x, y, theta],
     "params": {"gap": 0.4}}

Required: ``name``, ``workspace``, ``obstacles`` (may be ``[]``), ``start``, ``goal``,
``vehicle`` (a preset name or an object of :class:`~parkmind.scene.vehicle.VehicleParams`
fields, ``max_steer`` may replace ``min_turning_radius``). Optional: ``family``, ``params``
(name -> finite number), ``description``. Unknown keys are rejected (they are usually typos).

The top-level schema is a pydantic model; every problem (JSON syntax with line and column,
duplicate keys, wrong types, NaN/Infinity literals, bad polygons, unknown presets, start or
goal in collision) becomes a :class:`~parkmind.errors.ParkmindError` naming the file and the
field path (``obstacles[2][1][0]``, ``start``, ``vehicle.width``). Loading goes through
:meth:`Scene.build`, so scenes far from the origin get a local frame; :func:`scene_to_dict`
adds the origin back, so files always hold world coordinates.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError
from shapely.geometry import Polygon

from parkmind import jsonio
from parkmind.errors import SceneFormatError, UnknownPresetError
from parkmind.io.files import read_text
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import PRESETS, VehicleParams, vehicle_preset

Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]  # no bools, no strings, no NaN/inf
Text = Annotated[str, Field(strict=True)]
Vertex = tuple[Number, Number]  # [x, y] [m]
PoseList = tuple[Number, Number, Number]  # [x, y, theta] [m, m, rad]

MAX_SCENE_CHARS = 64 * 2**20  # [characters] largest scene JSON text accepted


class SceneFile(BaseModel):
    """Top-level schema of a scene JSON object (geometry is checked later by Scene.build)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: Annotated[str, Field(strict=True, min_length=1)]
    workspace: list[Vertex]
    obstacles: list[list[Vertex]]
    start: PoseList
    goal: PoseList
    vehicle: Any  # a preset name or a VehicleParams object; checked by _parse_vehicle
    family: Text = "custom"
    params: dict[str, Number] = Field(default_factory=dict)
    description: Text = ""


FIELDS = tuple(SceneFile.model_fields)
_HINTS = {
    "workspace": "the workspace is a list of [x, y] vertices in metres",
    "obstacles": "obstacles is a list of polygons, each a list of [x, y] vertices in metres",
    "start": "a pose is [x, y, theta] in metres and radians",
    "goal": "a pose is [x, y, theta] in metres and radians",
    "params": "params maps names to finite numbers",
}

_MESSAGES = {  # pydantic error type -> our wording
    "float_type": "must be a number",
    "finite_number": "must be a finite number (NaN and Infinity are not allowed)",
    "list_type": "must be a list",
    "tuple_type": "must be a list",
    "string_type": "must be a string",
    "dict_type": "must be an object",
    "string_too_short": "must not be empty",
}


# -- dict <-> Scene ------------------------------------------------------------------------------
def scene_from_dict(data: Any, *, source: str | None = None, check: bool = True) -> Scene:
    """Validate a decoded scene JSON object and build the :class:`Scene` (local frame).

    ``source`` (usually the file name) prefixes every error message. ``check=False`` skips the
    start/goal collision check (:meth:`Scene.check_task`), e.g. to show an edited scene whose goal
    was dragged into an obstacle.
    """
    if not isinstance(data, dict):
        raise SceneFormatError(
            f"the top level must be a JSON object {{\"name\": ..., \"workspace\": ...}}, got {_json_type(data)}",
            source=source,
        )
    try:
        model = SceneFile.model_validate(data)
    except ValidationError as exc:
        raise _format_validation_error(exc, source) from None
    vehicle = _parse_vehicle(model.vehicle, source)
    return Scene.build(
        name=model.name,
        workspace=model.workspace,
        obstacles=model.obstacles,
        start=model.start,
        goal=model.goal,
        vehicle=vehicle,
        family=model.family,
        params=dict(model.params),
        description=model.description,
        source=source,
        check=check,
    )


def scene_to_dict(scene: Scene) -> dict:
    """The scene as a JSON-ready dict in WORLD coordinates (``scene.origin`` added back).

    The vehicle is written as its preset name when it equals that preset exactly, else as an
    object of all :class:`VehicleParams` fields.
    """
    ox, oy = scene.origin
    preset = PRESETS.get(scene.vehicle.name)
    vehicle: str | dict = preset.name if preset == scene.vehicle else scene.vehicle.to_dict()

    def ring(poly: Any, field: str) -> list[list[float]]:
        if not isinstance(poly, Polygon) or poly.is_empty:
            raise SceneFormatError(f"must be a non-empty shapely Polygon to be written, got {poly!r}", field=field)
        if len(poly.interiors):
            raise SceneFormatError("has holes, which scene JSON cannot hold; model them as obstacles", field=field)
        return [[float(x) + ox, float(y) + oy] for x, y in list(poly.exterior.coords)[:-1]]

    def pose(p) -> list[float]:
        return [float(v) for v in scene.to_world(p).as_list()]

    return {
        "name": scene.name,
        "family": scene.family,
        "description": scene.description,
        "vehicle": vehicle,
        "workspace": ring(scene.workspace, "workspace"),
        "obstacles": [ring(o, f"obstacles[{i}]") for i, o in enumerate(scene.obstacles)],
        "start": pose(scene.start),
        "goal": pose(scene.goal),
        "params": {str(k): float(v) for k, v in scene.params.items()},
    }


# -- text and files ----------------------------------------------------------------------------
def scene_from_json(text: str, *, source: str | None = None, check: bool = True) -> Scene:
    """Parse scene JSON text (see the module docstring); ``check``: see :func:`scene_from_dict`."""
    if not text.strip():
        raise SceneFormatError('is empty; a scene JSON file holds one object {"name": ..., ...}', source=source)
    try:
        data = jsonio.loads(text, max_bytes=MAX_SCENE_CHARS, nonfinite=True)  # fields name non-finite numbers
    except jsonio.JsonInputError as exc:
        raise SceneFormatError(exc.detail, source=source) from None
    return scene_from_dict(data, source=source, check=check)


def scene_to_json(scene: Scene) -> str:
    """Scene JSON text: one top-level key per line, each vertex list on one line."""
    d = scene_to_dict(scene)

    def dump(value: Any) -> str:
        return json.dumps(value, allow_nan=False, ensure_ascii=False)

    lines = []
    for key, value in d.items():
        if key == "obstacles" and value:
            inner = ",\n".join(f"    {dump(o)}" for o in value)
            lines.append(f'  "obstacles": [\n{inner}\n  ]')
        else:
            lines.append(f"  {dump(key)}: {dump(value)}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def read_scene_json(path: str | os.PathLike) -> Scene:
    """Load a scene JSON file; errors name the file (see :func:`scene_from_json`)."""
    return scene_from_json(read_text(path, kind="scene JSON"), source=str(path))


def write_scene_json(scene: Scene, path: str | os.PathLike) -> None:
    """Write ``scene`` as a scene JSON file (WORLD frame; exact float round trip)."""
    text = scene_to_json(scene)
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise SceneFormatError(
            f"cannot write the scene file ({exc.strerror or exc}); check that the directory exists and is writable",
            source=str(path),
        ) from None


# -- helpers -----------------------------------------------------------------------------------
def _json_type(value: Any) -> str:
    names = {dict: "an object", list: "a list", str: "a string", bool: "a boolean", type(None): "null"}
    return names.get(type(value), "a number" if isinstance(value, (int, float)) else type(value).__name__)


def _loc_to_path(loc: tuple) -> str:
    path = ""
    for part in loc:
        path += f"[{part}]" if isinstance(part, int) else (f".{part}" if path else str(part))
    return path


def _describe(error: dict) -> tuple[str, str]:
    """(field path, message) for one pydantic error."""
    loc = tuple(error["loc"])
    path = _loc_to_path(loc)
    kind = error["type"]
    if kind == "missing" and len(loc) == 1:
        return path, "required field is missing"
    if kind == "extra_forbidden" and len(loc) == 1:
        return path, f"unknown field; allowed: {', '.join(FIELDS)}"
    if kind == "missing" and isinstance(loc[-1], int):
        hint = _HINTS.get(str(loc[0]))
        return path, f"missing entry {loc[-1]}" + (f" ({hint})" if hint else "")
    got = repr(error.get("input"))
    got = got if len(got) <= 60 else got[:57] + "..."
    ctx = error.get("ctx") or {}
    if kind == "too_long" and "actual_length" in ctx:
        message = f"has {ctx['actual_length']} entries, expected {ctx['max_length']}"
    else:
        message = _MESSAGES.get(kind) or error["msg"].rstrip(".")
        message = f"{message[0].lower()}{message[1:]}"
    if kind != "missing":
        message += f", got {got}"
    hint = _HINTS.get(str(loc[0]))
    return path, f"{message} ({hint})" if hint else message


def _format_validation_error(exc: ValidationError, source: str | None) -> SceneFormatError:
    problems = [_describe(e) for e in exc.errors()]
    field, message = problems[0]
    if len(problems) > 1:
        more = "; ".join(f"{p}: {m}" for p, m in problems[1:4])
        extra = f" and {len(problems) - 4} more" if len(problems) > 4 else ""
        message += f" [also: {more}{extra}]"
    return SceneFormatError(message, source=source, field=field)


def _parse_vehicle(value: Any, source: str | None) -> VehicleParams:
    if isinstance(value, str):
        try:
            return vehicle_preset(value)
        except UnknownPresetError as exc:
            where = f"{source}: " if source else ""
            exc.args = (f"{where}field 'vehicle': {exc.args[0]}; or give an object of vehicle parameters",)
            raise exc from None
    if isinstance(value, dict):
        for key in ("name", "kinematics"):
            if key in value and not isinstance(value[key], str):
                raise SceneFormatError(f"must be a string, got {value[key]!r}", source=source, field=f"vehicle.{key}")
        if "max_steer" in value:
            steer = value["max_steer"]
            ok = isinstance(steer, (int, float)) and not isinstance(steer, bool) and math.isfinite(steer)
            if not ok or not 0.0 < steer < math.pi / 2:
                raise SceneFormatError(
                    f"must be a steering angle in (0, pi/2) rad, got {steer!r}", source=source, field="vehicle.max_steer"
                )
        return VehicleParams.from_mapping(value, source=source)
    raise SceneFormatError(
        f"must be a preset name ({', '.join(PRESETS)}) or an object of vehicle parameters "
        f"(length, width, wheelbase, rear_overhang, min_turning_radius or max_steer), got {_json_type(value)}",
        source=source,
        field="vehicle",
    )
