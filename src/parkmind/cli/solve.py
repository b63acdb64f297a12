"""``parkmind solve`` and ``parkmind validate``: the low-level layer on its own.

Exit codes: 0 validated, 1 not validated (a status, with the reason printed), 2 bad input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from parkmind.cli.simulate import output_path, picture_path

EXIT_OK, EXIT_FAILED = 0, 1


def _print_result(result) -> None:
    for seg in result.segments:
        typer.echo(f"segment {seg.segment}: {seg.status:<22} {seg.iterations:4d} it  {seg.solve_time:6.3f} s")
    if result.metrics is not None:
        m = result.metrics
        typer.echo(f"metrics: gear shifts {m.gear_shifts}, mean |kappa| {m.mean_abs_curvature:.3f} 1/m, "
                   f"max |dkappa/ds| {m.max_abs_dcurvature_ds:.3f} 1/m^2, terminal error "
                   f"{m.terminal_position_error:.4f} m / {m.terminal_heading_error_deg:.3f} deg, "
                   f"{m.path_length:.2f} m in {m.duration:.1f} s")
    typer.echo(f"{'OK' if result.success else 'FAILED'}: {result.message} (total {result.timing['total']:.2f} s)")


def solve_command(
    scene: str = typer.Argument(..., help="Built-in scene name or a .json / .csv scene file."),
    plan: Path = typer.Argument(..., help="Maneuver plan JSON: {\"segments\": [{\"anchor\": [x, y, theta], "
                                          "\"mode\": ..., \"rationale\": ...}]}"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", callback=output_path, help="Write the result JSON here."),
    png: Optional[Path] = typer.Option(None, "--png", callback=picture_path,
                                       help="Write a picture of the trajectory (.png/.svg/.pdf)."),
    soft_constraints: bool = typer.Option(True, "--soft-constraints/--no-soft-constraints",
                                          help="Adaptive terminal regions (Algorithm 1), or every endpoint a task goal."),
) -> None:
    """Ground PLAN on SCENE, solve the segment OCPs in sequence, validate (exit 0 validated, 1 not)."""
    from parkmind.io import load_scene, write_result_json
    from parkmind.ocp.grounding import GroundingParams
    from parkmind.ocp.sequential import PlanOptions, solve_plan
    from parkmind.plan.schema import load_plan

    sc = load_scene(scene)
    pl = load_plan(plan, sc)
    options = PlanOptions(grounding=GroundingParams(soft_constraints=soft_constraints))
    result = solve_plan(sc, pl, options)
    _print_result(result)
    if out is not None:
        typer.echo(f"wrote {write_result_json(result.to_dict(sc), out)}")
    if png is not None and result.trajectory is not None:
        from parkmind.viz import render_trajectory

        render_trajectory(sc, result.trajectory, anchors=[g.anchor for g in result.grounded], path=png)
        typer.echo(f"wrote {png}")
    raise typer.Exit(EXIT_OK if result.success else EXIT_FAILED)


def validate_command(
    scene: str = typer.Argument(..., help="Built-in scene name or a .json / .csv scene file."),
    result: Path = typer.Argument(..., help="A result JSON written by `parkmind solve --out` (or plan)."),
    soft_constraints: bool = typer.Option(True, "--soft-constraints/--no-soft-constraints",
                                          help="Ground the result's plan as it was solved."),
) -> None:
    """Re-check a result's trajectory with the independent validator (exit 0 valid, 1 not)."""
    from parkmind.io import load_scene, read_result_json, result_plan_and_trajectory
    from parkmind.ocp.grounding import GroundingParams, ground_plan
    from parkmind.validation import validate

    sc = load_scene(scene)
    data = read_result_json(result)
    if data.get("scene") not in (None, sc.name):
        typer.echo(f"note: result was computed for scene {data.get('scene')!r}, validating against {sc.name!r}", err=True)
    plan, traj = result_plan_and_trajectory(data, sc, source=str(result))
    grounded = ground_plan(plan, sc, GroundingParams(soft_constraints=soft_constraints))
    report = validate(sc, traj, grounded)
    for err in report.errors:
        typer.echo(f"  {err.kind:<16} segment {err.segment}: {err.message}")
    typer.echo("valid" if report.ok else f"INVALID: {len(report.errors)} error(s)")
    raise typer.Exit(EXIT_OK if report.ok else EXIT_FAILED)
