"""Pictures of a result for download, drawn by :mod:`parkmind.viz` exactly as the CLI draws them:
the trajectory PNG of ``parkmind plan --png`` and the closed-loop GIF of ``parkmind plan
--simulate --gif`` (default controller, no disturbance: the run of the result's ``simulation``)."""

from __future__ import annotations

import tempfile
from pathlib import Path

from parkmind.errors import SceneFormatError
from parkmind.io import reference_from_result, result_trajectory
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene

GIF_FPS = 10.0  # the defaults of `parkmind plan --simulate --gif`
GIF_MAX_FRAMES = 150


def _anchors(scene: Scene, data: dict) -> list[Pose]:
    """The anchors of the result's grounded segments, local frame (the CLI draws these)."""
    anchors = []
    for i, region in enumerate(data.get("grounding") or []):
        try:
            x, y, theta = (float(v) for v in region["anchor"])
        except (KeyError, TypeError, ValueError):
            raise SceneFormatError("must hold an anchor [x, y, theta]", source="result", field=f"grounding[{i}]") from None
        anchors.append(scene.to_local(Pose(x, y, theta)))
    return anchors


def trajectory_png(scene: Scene, data: dict) -> bytes:
    """PNG of the result's trajectory with its anchors (``parkmind plan --png``)."""
    from parkmind.viz import trajectory_png_bytes

    return trajectory_png_bytes(scene, result_trajectory(data, scene, source="result"), anchors=_anchors(scene, data))


def simulation_gif(scene: Scene, data: dict) -> bytes:
    """GIF of the closed-loop run of the result's trajectory (``parkmind plan --simulate --gif``)."""
    from parkmind.control import ControllerParams, Disturbances, simulate
    from parkmind.viz import animate_simulation

    reference, validated = reference_from_result(data, scene, source="result")
    if reference is None:
        raise SceneFormatError("is null: the planner produced nothing to execute", source="result", field="trajectory")
    sim = simulate(scene, reference, ControllerParams(), Disturbances(), plan_validated=validated)
    with tempfile.TemporaryDirectory(prefix="parkmind-gif-") as tmp:
        path = animate_simulation(scene, reference, sim, Path(tmp) / "run.gif", fps=GIF_FPS, max_frames=GIF_MAX_FRAMES)
        return path.read_bytes()
