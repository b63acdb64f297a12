"""Result JSON files (``parkmind solve`` / ``plan`` output): write them, read them back.

Results are written in the WORLD frame (the scene file's frame). Non-finite numbers become
``null`` so the files are strict JSON. Reading a result back gives the plan and the trajectory in
the scene's local frame, ready for :func:`parkmind.validation.validate` or a controller.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from parkmind.errors import SceneFormatError
from parkmind.io.files import read_json_object
from parkmind.plan.schema import parse_plan
from parkmind.plan.types import ManeuverPlan
from parkmind.redact import redact_text
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory, trajectory_fields

MAX_KNOTS = 200_000  # [-] knots of a result trajectory accepted (a 60 s plan has a few hundred)
_NONE = object()


def json_ready(value: Any) -> Any:
    """Strict-JSON form: numpy scalars/arrays to Python, NaN/inf to None, tuples to lists."""
    if isinstance(value, dict):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_ready(value.tolist())
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def dumps_result(data: dict) -> str:
    """Strict JSON text of a result dict (NaN/inf -> null), redacted (:mod:`parkmind.redact`)."""
    return redact_text(json.dumps(json_ready(data), indent=1, allow_nan=False))


def write_result_json(data: dict, path: str | os.PathLike) -> Path:
    """Write a result dict (e.g. ``PlanResult.to_dict(scene)``) to ``path``; parent dirs are created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps_result(data) + "\n", encoding="utf-8")
    return path


def read_result_json(path: str | os.PathLike) -> dict:
    """Read a result file as a dict (SceneFormatError when it is missing or not a JSON object)."""
    return read_json_object(path, kind="result")


def result_plan_and_trajectory(data: dict, scene: Scene, *, source: str | None = None) -> tuple[ManeuverPlan, Trajectory]:
    """The plan and the trajectory of a result dict, in ``scene``'s local frame."""
    if "plan" not in data:
        raise SceneFormatError("missing", source=source, field="plan")
    plan = parse_plan(data["plan"], scene, source=source)
    return plan, result_trajectory(data, scene, source=source)


def result_trajectory(data: dict, scene: Scene, *, source: str | None = None) -> Trajectory:
    """The trajectory of a result dict in ``scene``'s local frame (results of planners without a
    sparse plan, such as Hybrid A*, have ``"plan": null`` but a trajectory)."""
    traj = data.get("trajectory")
    if not isinstance(traj, dict):
        raise SceneFormatError("missing (the planner produced no trajectory)", source=source, field="trajectory")
    kinematics = traj.get("kinematics", "bicycle")
    if kinematics != scene.vehicle.kinematics:
        raise SceneFormatError(f"is for kinematics {kinematics!r} but the scene's vehicle {scene.vehicle.name!r} is "
                               f"{scene.vehicle.kinematics!r}; use the scene the result was planned on",
                               source=source, field="trajectory")
    names = trajectory_fields(kinematics)
    missing = [k for k in names if k not in traj]
    if missing:
        raise SceneFormatError(f"missing arrays {missing}", source=source, field="trajectory")
    for k in names:
        values = traj[k]
        if not isinstance(values, list):
            raise SceneFormatError(f"{k!r} must be an array of numbers", source=source, field="trajectory")
        if len(values) > MAX_KNOTS:
            raise SceneFormatError(f"{k!r} has {len(values)} knots; at most {MAX_KNOTS} are accepted", source=source,
                                   field="trajectory")
        bad = next((v for v in values if not (v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)))),
                   _NONE)
        if bad is not _NONE:
            raise SceneFormatError(f"{k!r} holds {bad!r}; every entry must be a number (or null)", source=source,
                                   field="trajectory")
    try:
        arrays = {k: np.asarray([np.nan if v is None else v for v in traj[k]], dtype=float) for k in names}
        arrays["segment"] = traj.get("segment")
        arrays["kinematics"] = kinematics
        return Trajectory.from_dict(arrays, origin=scene.origin)
    except (TypeError, ValueError) as exc:
        raise SceneFormatError(f"malformed arrays: {exc}", source=source, field="trajectory") from None


def reference_from_result(data: dict, scene: Scene, *, source: str | None = None) -> tuple[Trajectory | None, bool]:
    """``(reference, plan_validated)`` of a result dict: its trajectory in ``scene``'s local frame
    (None when the result says ``"trajectory": null``, i.e. planning produced nothing to execute)
    and its ``success`` flag. Raises :class:`SceneFormatError` for anything malformed."""
    success = data.get("success")
    if not isinstance(success, bool):
        raise SceneFormatError(f"must be true or false, got {success!r}", source=source, field="success")
    if "trajectory" in data and data["trajectory"] is None:
        return None, success
    if "plan" not in data:
        raise SceneFormatError("missing", source=source, field="plan")
    if data["plan"] is None:  # a planner without a sparse plan (Hybrid A*, Direct OCP, ...)
        reference = result_trajectory(data, scene, source=source)
    else:
        _, reference = result_plan_and_trajectory(data, scene, source=source)
    bad = [name for name in reference.fields if not np.all(np.isfinite(getattr(reference, name)))]
    if bad:
        raise SceneFormatError(f"arrays {bad} contain null, NaN or infinite values", source=source, field="trajectory")
    if len(reference) < 2:
        raise SceneFormatError(f"needs at least 2 knots to execute, got {len(reference)}", source=source,
                               field="trajectory")
    if np.any(np.diff(reference.t) <= 0.0):
        raise SceneFormatError("times 't' must increase strictly", source=source, field="trajectory")
    return reference, success
