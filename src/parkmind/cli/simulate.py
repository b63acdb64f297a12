"""``parkmind simulate``: execute a result's reference trajectory in closed loop (paper §IV).

The reference is the ``trajectory`` of a result JSON written by ``parkmind solve`` or
``parkmind plan``; :func:`parkmind.control.simulate` tracks it with the Stanley--PID controller
and checks the exact footprint every step. ``plan_validated`` is the result's ``success``: a
result that did not validate but has a trajectory is still executed (and can at best be
``reached``, never a closed-loop success).

Exit codes: 0 closed-loop success, 1 not (collision, boundary, timeout, goal missed, plan not
validated, or no trajectory to execute), 2 bad input (the root group's ParkmindError policy).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Optional, Tuple

import typer

if TYPE_CHECKING:  # the library is imported inside the commands: `parkmind --help` stays fast
    from parkmind.scene.scene import Scene
    from parkmind.trajectory import Trajectory

EXIT_OK, EXIT_FAILED = 0, 1
SIMULATION_FORMAT = "parkmind-simulation/1"
PICTURE_SUFFIXES = (".png", ".svg", ".pdf")


def output_path(value: Optional[Path]) -> Optional[Path]:
    """typer callback: a file this command will write, checked before any work is done (not a
    folder; its folder exists or can be created, and is writable)."""
    if value is None:
        return value
    if value.is_dir():
        raise typer.BadParameter(f"{value} is a folder; give a file name")
    folder = value.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir() or not os.access(folder, os.W_OK | os.X_OK):
        raise typer.BadParameter(f"{value}: cannot create a file there ({folder} is not a writable folder)")
    return value


def picture_path(value: Optional[Path]) -> Optional[Path]:
    """typer callback: a static picture path (.png, .svg or .pdf)."""
    if value is not None and value.suffix.lower() not in PICTURE_SUFFIXES:
        raise typer.BadParameter(f"{value}: picture format follows the suffix; use one of {', '.join(PICTURE_SUFFIXES)}")
    return output_path(value)


def gif_path(value: Optional[Path]) -> Optional[Path]:
    """typer callback: an animation path (.gif)."""
    if value is not None and value.suffix.lower() != ".gif":
        raise typer.BadParameter(f"{value}: animations are written as GIF; use the suffix .gif")
    return output_path(value)


def summary_lines(scene: Scene, sim) -> list[str]:
    """A short human summary of a run: status, final errors, tracking errors, collision, verdict."""
    from parkmind.control import GOAL_HEADING_TOL_DEG, GOAL_POSITION_TOL
    from parkmind.scene.pose import Pose

    lines = [
        f"closed loop: {sim.status} after {sim.duration:.1f} s, "
        f"{sim.segments_completed}/{sim.segments_total} segment(s): {sim.message}",
        f"final error: {sim.final_position_error:.4f} m, {sim.final_heading_error_deg:.3f} deg "
        f"(tolerance {GOAL_POSITION_TOL:.2f} m, {GOAL_HEADING_TOL_DEG:g} deg)",
        f"tracking: lateral max {sim.max_lateral_error:.4f} m, rms {sim.rms_lateral_error:.4f} m; "
        f"heading max {sim.max_heading_error_deg:.3f} deg, rms {sim.rms_heading_error_deg:.3f} deg",
    ]
    c = sim.collision
    if c is not None:
        what = f"obstacle {c.obstacle}" if c.kind == "obstacle" else "workspace boundary"
        w = scene.to_world(Pose(*c.pose))
        depth = "n/a" if not math.isfinite(c.depth) else f"{c.depth:.4f} m"
        lines.append(f"collision: {what} at t = {c.time:.2f} s (first contact {c.contact_time:.3f} s), depth {depth}, "
                     f"pose ({w.x:.3f}, {w.y:.3f}, {w.theta:.3f}) [world]")
    if sim.success:
        lines.append("OK: closed-loop success")
    elif sim.status == "reached":
        lines.append("FAILED: reached the goal, but the plan was not validated")
    else:
        lines.append(f"FAILED: closed loop {sim.status}")
    return lines


def execute(scene: Scene, reference: Trajectory, *, plan_validated: bool, params, disturbances):
    """Simulate and print the summary; returns the SimulationResult."""
    from parkmind.control import simulate

    sim = simulate(scene, reference, params, disturbances, plan_validated=plan_validated)
    for line in summary_lines(scene, sim):
        typer.echo(line)
    return sim


def draw(scene: Scene, reference: Trajectory, sim, *, png: Path | None = None, gif: Path | None = None,
         fps: float = 10.0, max_frames: int = 150) -> None:
    """Write the requested pictures of a run (static picture, GIF animation)."""
    if png is not None:
        from parkmind.viz import render_simulation

        render_simulation(scene, reference, sim, png)
        typer.echo(f"wrote {png}")
    if gif is not None:
        from parkmind.viz import animate_simulation

        animate_simulation(scene, reference, sim, gif, fps=fps, max_frames=max_frames)
        typer.echo(f"wrote {gif}")


def simulate_command(
    scene: str = typer.Argument(..., help="Built-in scene name or a .json / .csv scene file."),
    result: Path = typer.Argument(..., help="A result JSON written by `parkmind solve --out` or `parkmind plan --out`."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", callback=output_path, help="Write the simulation JSON here."),
    gif: Optional[Path] = typer.Option(None, "--gif", callback=gif_path, help="Write an animation of the run (.gif)."),
    png: Optional[Path] = typer.Option(None, "--png", callback=picture_path,
                                       help="Write a picture of reference vs executed path (.png/.svg/.pdf)."),
    steering_bias: float = typer.Option(0.0, "--steering-bias", help="Constant steering misalignment (rad)."),
    initial_offset: Tuple[float, float, float] = typer.Option(
        (0.0, 0.0, 0.0), "--initial-offset",
        help="Start offset LON LAT DTHETA (m, m, rad) in the first reference pose's frame, lateral > 0 left."),
    fps: float = typer.Option(10.0, "--fps", min=1.0, max=50.0, help="GIF playback frames per second."),
    max_frames: int = typer.Option(150, "--max-frames", min=2, help="GIF frames at most (the run is subsampled)."),
) -> None:
    """Execute RESULT's trajectory on SCENE in closed loop (exit 0 success, 1 not, 2 bad input)."""
    from parkmind.control import ControllerParams, Disturbances
    from parkmind.control.record import simulation_record
    from parkmind.io import load_scene, read_result_json, reference_from_result, write_result_json

    sc = load_scene(scene)
    data = read_result_json(result)
    if data.get("scene") not in (None, sc.name):
        typer.echo(f"note: result was computed for scene {data.get('scene')!r}, simulating on {sc.name!r}", err=True)
    reference, validated = reference_from_result(data, sc, source=str(result))
    if reference is None:
        typer.echo(f"FAILED: nothing to execute: the result has no trajectory ({data.get('message') or 'planning failed'})")
        raise typer.Exit(EXIT_FAILED)
    if validated:  # the file's word is not enough: re-run the validator on its trajectory
        from parkmind.io import result_plan_and_trajectory
        from parkmind.planning.recheck import recheck_result

        plan = None if data.get("plan") is None else result_plan_and_trajectory(data, sc, source=str(result))[0]
        report = recheck_result(sc, plan, reference)
        if not report.ok:
            validated = False
            typer.echo(f"note: {result} says success, but its trajectory is INVALID ({report.summary()}); "
                       "executing it as an invalid plan", err=True)
    params = ControllerParams()
    disturbances = Disturbances(initial_offset=initial_offset, steering_bias=steering_bias)
    sim = execute(sc, reference, plan_validated=validated, params=params, disturbances=disturbances)
    if out is not None:
        record = {"format": SIMULATION_FORMAT, "scene": sc.name, "result": str(result),
                  **simulation_record(sc, sim, params, disturbances)}
        typer.echo(f"wrote {write_result_json(record, out)}")
    draw(sc, reference, sim, png=png, gif=gif, fps=fps, max_frames=max_frames)
    raise typer.Exit(EXIT_OK if sim.success else EXIT_FAILED)
