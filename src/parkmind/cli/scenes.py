"""``parkmind scenes``: list, show and export scenes.

SCENE arguments are anything :func:`parkmind.io.load_scene` accepts: a built-in name, a scene
``.json`` file or a TPCAP ``.csv`` case. Poses are printed in WORLD coordinates (the files'
frame); clearances and the clearance radius rho (eq. 3) are frame independent.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer

from parkmind.viz.limits import MAX_SIZE_PX, MIN_SIZE_PX  # numbers only (no matplotlib)

if TYPE_CHECKING:  # the library is imported inside the commands: `parkmind --help` stays fast
    from parkmind.scene.scene import Scene

PICTURE_SUFFIXES = (".png", ".svg", ".pdf")

scenes_app = typer.Typer(
    help="List, inspect and export parking scenes.",
    no_args_is_help=True,
    context_settings={"help_option_names": ["-h", "--help"]},
    rich_markup_mode=None,  # plain click help: rendering it with rich costs more than the rest of start-up
)


# -- library-level helpers (pure: no printing) ----------------------------------------------------
def format_params(params) -> str:
    """``k=v`` pairs of a scene's tightness parameters, numbers with 4 significant digits."""
    return ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in params.items())


def fmt(value: float, digits: int) -> str:
    """Fixed-point text without a negative zero ("-0.000")."""
    text = f"{value:.{digits}f}"
    return f"{0.0:.{digits}f}" if float(text) == 0.0 else text


def scene_summary(scene: Scene, *, rho_cap: float | None = None) -> dict:
    """The numbers ``scenes show`` prints, as a JSON-ready dict (lengths in metres): the geometry
    (:func:`parkmind.geometry.summary.scene_summary`, ``rho_cap`` None: its default
    :data:`~parkmind.geometry.summary.RHO_CAP`) and the scene features knowledge retrieval matches."""
    from parkmind.geometry.summary import RHO_CAP
    from parkmind.geometry.summary import scene_summary as geometric_summary
    from parkmind.knowledge.features import scene_features

    rho_cap = RHO_CAP if rho_cap is None else rho_cap
    return {**geometric_summary(scene, rho_cap=rho_cap), "features": scene_features(scene).to_dict()}


def summary_lines(summary: dict) -> list[str]:
    """Human-readable ``key  value`` lines of :func:`scene_summary`."""
    veh, ws = summary["vehicle"], summary["workspace"]
    turning = (
        f"R_min {veh['min_turning_radius_m']:.2f} m" if veh["kinematics"] == "bicycle" else "turns in place"
    )
    rows = [
        ("name", summary["name"]),
        ("family", summary["family"]),
    ]
    if summary["description"]:
        rows.append(("description", summary["description"]))
    if summary["params"]:
        rows.append(("params", format_params(summary["params"])))
    rows += [
        (
            "vehicle",
            f"{veh['name']} ({veh['kinematics']}): {veh['length_m']:.2f} x {veh['width_m']:.2f} m, "
            f"wheelbase {veh['wheelbase_m']:.2f} m, {turning}",
        ),
        (
            "workspace",
            f"{ws['width_m']:.2f} x {ws['height_m']:.2f} m, {ws['vertices']} vertices, "
            f"area {ws['area_m2']:.1f} m^2 (free {ws['free_area_m2']:.1f} m^2)",
        ),
        ("obstacles", str(summary["obstacle_count"])),
    ]
    if summary["origin"] != [0.0, 0.0]:
        rows.append(("local origin", f"({summary['origin'][0]:.10g}, {summary['origin'][1]:.10g}) m (world)"))
    for label in ("start", "goal"):
        p = summary[label]
        x, y, th = p["world"]
        what = "obstacle" if p["clearance_kind"] == "obstacle" else "workspace edge"
        nearest = what + ("" if p["clearance_index"] is None else f" {p['clearance_index']}")
        value = "-inf" if p["clearance_m"] is None else f"{p['clearance_m']:+.3f}"
        rows += [
            (label, f"x {fmt(x, 3)} m, y {fmt(y, 3)} m, theta {fmt(th, 4)} rad ({fmt(p['theta_deg'], 1)} deg)  [world]"),
            ("  clearance", f"{value} m (nearest: {nearest})"),
            ("  rho", f"{p['rho_m']:.3f} m (cap {summary['rho_cap_m']:g} m)"),
        ]
    from parkmind.knowledge.features import FEATURES

    rows.append(("features", "(from the geometry; knowledge retrieval matches these, docs/knowledge.md)"))
    for name, value in summary.get("features", {}).items():
        unit = FEATURES[name].unit
        text = (f"{value:.3f}" if isinstance(value, float) else str(value).lower() if isinstance(value, bool)
                else str(value))
        rows.append((f"  {name}", text + (f" {unit}" if unit not in ("", "-") else "")))
    width = max(len(k) for k, _ in rows)
    return [f"{k.ljust(width)}  {v}" for k, v in rows]


def _picture_path(value: Optional[Path]) -> Optional[Path]:
    if value is not None and value.suffix.lower() not in PICTURE_SUFFIXES:
        raise typer.BadParameter(f"{value}: picture format follows the suffix; use one of {', '.join(PICTURE_SUFFIXES)}")
    return value


# -- commands ------------------------------------------------------------------------------------
@scenes_app.command("list")
def list_scenes(
    family: Optional[str] = typer.Option(None, "--family", "-f", help="Only scenes of this family."),
    robot: bool = typer.Option(False, "--robot", help="The robot suite (differential drive) instead of the car suite."),
) -> None:
    """Table of the built-in scenes: name, family, vehicle, tightness parameters, description."""
    from rich.console import Console
    from rich.table import Table

    from parkmind.scene.builtin import builtin_scene, builtin_suite, robot_names

    suite = [builtin_scene(n) for n in robot_names()] if robot else builtin_suite()
    scenes = [s for s in suite if family is None or s.family == family]
    if family is not None and not scenes:
        families = sorted({s.family for s in builtin_suite()})
        raise typer.BadParameter(f"no built-in scene has family {family!r}; families: {', '.join(families)}")
    table = Table(title=f"{len(scenes)} built-in scenes", title_justify="left")
    table.add_column("name", no_wrap=True, style="bold")
    table.add_column("family", no_wrap=True)
    table.add_column("vehicle", no_wrap=True)
    table.add_column("params")
    table.add_column("description")
    for s in scenes:
        table.add_row(s.name, s.family, s.vehicle.name, format_params(s.params), s.description)
    Console(markup=False, highlight=False).print(table)


@scenes_app.command("show")
def show_scene(
    scene_spec: str = typer.Argument(..., metavar="SCENE", help="Built-in name, scene .json or TPCAP .csv."),
    png: Optional[Path] = typer.Option(
        None, "--png", callback=_picture_path, help="Write the picture here (.png, .svg or .pdf)."
    ),
    json_out: Optional[Path] = typer.Option(
        None, "--json", help="Write the summary plus the scene (world frame) as JSON here."
    ),
    size: int = typer.Option(768, "--size", min=MIN_SIZE_PX, max=MAX_SIZE_PX,
                             help=f"Picture size: longer side in pixels ({MIN_SIZE_PX}..{MAX_SIZE_PX})."),
    rho_cap: Optional[float] = typer.Option(
        None, "--rho-cap", min=0.0, help="Cap of the clearance radius rho [m] (default: RHO_CAP of geometry.summary, 1 m)."
    ),
) -> None:
    """Summary of one scene (poses in world coordinates, clearance and rho at start and goal)."""
    from parkmind.io import load_scene, scene_to_dict

    scene = load_scene(scene_spec)
    summary = scene_summary(scene, rho_cap=rho_cap)
    for line in summary_lines(summary):
        typer.echo(line)
    if json_out is not None:
        doc = dict(summary, scene=scene_to_dict(scene))
        json_out.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
        typer.echo(f"wrote {json_out}")
    if png is not None:
        from parkmind.viz import render_scene  # lazy: only this command draws

        render_scene(scene, png, size_px=size)
        typer.echo(f"wrote {png}")


@scenes_app.command("export")
def export_scenes(
    directory: Path = typer.Argument(..., metavar="DIR", help="Output directory (created if missing)."),
) -> None:
    """Write every built-in scene as DIR/<name>.json (world frame) and print the count."""
    from parkmind.io import write_scene_json
    from parkmind.scene.builtin import builtin_names, builtin_scene

    directory.mkdir(parents=True, exist_ok=True)
    names = builtin_names()
    for name in names:
        write_scene_json(builtin_scene(name), directory / f"{name}.json")
    typer.echo(f"wrote {len(names)} scenes to {directory}")


@scenes_app.command("certify")
def certify_scenes(
    names: Optional[list[str]] = typer.Argument(
        None, metavar="[NAMES...]", help="Built-in scene names (default: all car scenes; 'robot': the robot suite)."
    ),
    out: Optional[Path] = typer.Option(
        None, "--out", help="Certificate folder (default: the package's parkmind/scene/builtin/certificates)."
    ),
    budget: Optional[float] = typer.Option(
        None, "--budget", min=1.0,
        help="Budget [s] of each generous tier (default: GENEROUS_BUDGET of bench.certify, 300 s; the ha-default "
             "tier keeps 60 s).",
    ),
    force: bool = typer.Option(False, "--force", help="Recertify even scenes whose certificate is still valid."),
    check: bool = typer.Option(
        False, "--check", help="Only check the existing certificates (no planning); exit 1 if any is missing or stale."
    ),
) -> None:
    """Prove built-in scenes feasible: plan each with a ladder of planners (default Hybrid A*,
    finer Hybrid A*, HA*+OCP), cheapest first, and keep the validated reference trajectory as
    DIR/<name>.json. Still-valid certificates are kept unless --force. Exit 1 if a scene stays
    uncertified. See docs/builtin-suite.md."""
    from parkmind.bench.certify import (
        GENEROUS_BUDGET,
        certificate_path,
        certify_scene,
        check_certificate,
        load_certificate,
        write_certificate,
    )
    from parkmind.scene.builtin import builtin_names, builtin_scene, robot_names

    budget = GENEROUS_BUDGET if budget is None else budget
    wanted = [m for n in (names or builtin_names()) for m in (robot_names() if n == "robot" else [n])]
    unknown = [n for n in wanted if n not in builtin_names() + robot_names()]
    if unknown:
        raise typer.BadParameter(f"not built-in scene(s): {', '.join(unknown)}; see `parkmind scenes list`")
    failed, default_failed, total = [], [], 0
    for name in wanted:
        scene = builtin_scene(name)
        cert, state = None, "missing"
        if certificate_path(name, out).is_file():
            cert = load_certificate(name, out)
            verdict = check_certificate(scene, cert)
            state = "valid" if verdict.ok else "stale: " + "; ".join(verdict.problems)
        if check or (state == "valid" and not force):
            if state != "valid":
                failed.append(name)
                typer.echo(f"{name:16s} {state}")
                continue
        else:
            result = certify_scene(scene, budget=budget)
            if not result.success:
                failed.append(name)
                tried = ", ".join(f"{a['tier']} {a['status']}" for a in result.attempts)
                typer.echo(f"{name:16s} NOT CERTIFIED ({tried})")
                continue
            cert, state = result.certificate, "certified"
            write_certificate(cert, out)
        size = certificate_path(name, out).stat().st_size
        total += size
        default = next((a for a in cert["attempts"] if a["tier"] == "ha-default"), None)
        if default is not None and not default["success"]:
            default_failed.append(name)
        ha = "-" if default is None else ("solved" if default["success"] else default["status"])
        typer.echo(f"{name:16s} {state:9s} tier {cert['tier']:11s} default HA* {ha:16s} "
                   f"{cert['metrics']['gear_shifts']:>2} gear shifts  {size / 1024:5.1f} kB")
    typer.echo(f"{len(wanted) - len(failed)}/{len(wanted)} certified, {total / 1024:.0f} kB in "
               f"{certificate_path('x', out).parent}; default Hybrid A* fails on {len(default_failed)}: "
               f"{', '.join(default_failed) or 'none'}")
    if failed:
        typer.echo(f"uncertified or stale: {', '.join(failed)}", err=True)
        raise typer.Exit(1)


@scenes_app.command("generate")
def generate_scenes(
    out: Path = typer.Option(..., "--out", "-o", help="Write the training manifest (JSON) here."),
    count: int = typer.Option(30, "--count", min=1, help="Samples per family."),
    seed: int = typer.Option(16, "--seed", help="Seed of the sampler."),
    workers: int = typer.Option(1, "--workers", min=1, help="Processes that certify in parallel."),
    budget: float = typer.Option(60.0, "--budget", min=1.0, help="Budget of the fine certification rung [s]."),
) -> None:
    """Sample the training suite of `parkmind evolve` from the family generators, keep the certified scenes."""
    from parkmind.evolve.training import generate_training
    from parkmind.knowledge.store import write_json_atomic

    def line(r: dict) -> None:
        state = f"kept ({r['certified_by']}, {r.get('gear_changes')} gear changes)" if r["kept"] else r["reason"]
        typer.echo(f"{r['name']:24s} {state}"[:160])

    manifest = generate_training(count, seed, workers=workers, budget=budget, progress=line)
    write_json_atomic(out, manifest)
    typer.echo(f"wrote {out}: {len(manifest['instances'])} kept, {len(manifest['dropped'])} dropped")
