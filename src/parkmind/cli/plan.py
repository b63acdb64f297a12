"""``parkmind plan``: the online loop end to end (decide → ground → OCPs → validate → feedback).

Exit codes: 0 planned and validated, 1 not, 2 bad input. With ``--simulate`` the final trajectory
is also executed in closed loop (``parkmind.control.simulate``) and 0 needs both: planning
validated AND closed-loop success.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from parkmind.cli.simulate import gif_path, output_path, picture_path

EXIT_OK, EXIT_FAILED = 0, 1


def plan_command(
    scene: str = typer.Argument(..., help="Built-in scene name or a .json / .csv scene file."),
    planner: str = typer.Option("se-llm-ocp", "--planner",
                                help="se-llm-ocp (the method), hybrid-astar, direct-ocp, ha-ocp or smc-ocp."),
    budget: float = typer.Option(60.0, "--budget", min=0.1, help="Wall-clock planning budget [s]."),
    decider: str = typer.Option("geometric", "--decider", help="geometric (embedded), openai, replay, or module:Class of your own."),
    base_url: Optional[str] = typer.Option(None, "--base-url", help="OpenAI-compatible server, e.g. http://localhost:11434/v1"),
    model: Optional[str] = typer.Option(None, "--model", help="Model name on that server."),
    image: bool = typer.Option(True, "--image/--no-image", help="Attach the scene picture to the decision prompt."),
    attempts: int = typer.Option(3, "--attempts", min=1, help="Attempt budget (the paper uses 3)."),
    feedback: bool = typer.Option(True, "--feedback/--no-feedback", help="Failure feedback between attempts."),
    soft_constraints: bool = typer.Option(True, "--soft-constraints/--no-soft-constraints",
                                          help="Adaptive terminal regions (Algorithm 1), or every endpoint a task goal."),
    kb: str = typer.Option("shipped", "--kb", help="Knowledge base: a JSON file, `shipped` (the evolved base that "
                                                   "ships with parkmind, default) or `empty` (zero-shot)."),
    record: Optional[Path] = typer.Option(None, "--record", callback=output_path, help="Write the LLM transcript (JSONL) here."),
    transcript: Optional[Path] = typer.Option(None, "--transcript", help="Transcript to replay (--decider replay)."),
    llm_timeout: float = typer.Option(60.0, "--llm-timeout", min=0.001,
                                      help="Timeout of one LLM request in seconds (--decider openai; cut to the time left)."),
    llm_retries: int = typer.Option(3, "--llm-retries", min=0,
                                    help="Retries of an LLM server fault (--decider openai; each within the budget)."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", callback=output_path, help="Write the result JSON here."),
    png: Optional[Path] = typer.Option(None, "--png", callback=picture_path, help="Write a picture of the trajectory (.png/.svg)."),
    simulate: bool = typer.Option(False, "--simulate", help="Execute the final trajectory in closed loop (Stanley-PID)."),
    gif: Optional[Path] = typer.Option(None, "--gif", callback=gif_path, help="With --simulate: animation of the run (.gif)."),
) -> None:
    """Plan SCENE end to end with a decider and the OCP layer (exit 0 validated, 1 not)."""
    from parkmind.errors import ConfigError
    from parkmind.io import load_scene, write_result_json
    from parkmind.planning.request import PlanRequest, plan_scene
    from parkmind.redact import redact_text

    if gif is not None and not simulate:
        raise ConfigError("--gif animates the closed-loop run; add --simulate")
    sc = load_scene(scene)
    request = PlanRequest(planner=planner, budget=budget, decider=decider, base_url=base_url, model=model, image=image,
                          attempts=attempts, feedback=feedback, soft_constraints=soft_constraints, knowledge=kb,
                          simulate=simulate, record=record, transcript=transcript, llm_timeout=llm_timeout,
                          llm_retries=llm_retries)
    outcome = plan_scene(sc, request)
    if outcome.online is not None:
        result = outcome.online
        for a in result.attempts:
            res = a.result
            what = res.message if res is not None else a.proposal.error
            spent = sum(a.timing.values())  # decide + solve + feedback [s]
            typer.echo(redact_text(f"attempt {a.index + 1}: {'validated' if a.success else 'failed'} in {spent:.1f} s "
                                   f"- {what}"))
        typer.echo(f"{'OK' if result.success else 'FAILED'}: {sc.name} with decider {result.decider.get('name')} in "
                   f"{len(result.attempts)} attempt(s), {result.timing['total']:.2f} s")
    else:
        result = outcome.baseline
        typer.echo(redact_text(f"{'OK' if result.success else 'FAILED'}: {sc.name} with {planner}: {result.message} "
                               f"({result.timing.get('total', 0.0):.2f} s)"))
    if simulate:
        from parkmind.cli.simulate import summary_lines

        lines = (["closed loop: nothing to execute (no trajectory)"] if outcome.simulation is None
                 else summary_lines(sc, outcome.simulation))
        for line in lines:
            typer.echo(line)
    if out is not None:
        typer.echo(f"wrote {write_result_json(outcome.data, out)}")
    if png is not None and outcome.trajectory is not None:
        from parkmind.viz import render_trajectory

        render_trajectory(sc, outcome.trajectory, anchors=[g.anchor for g in outcome.grounded], path=png)
        typer.echo(f"wrote {png}")
    if outcome.simulation is not None and gif is not None:
        from parkmind.cli.simulate import draw

        draw(sc, outcome.trajectory, outcome.simulation, gif=gif)
    raise typer.Exit(EXIT_OK if outcome.success else EXIT_FAILED)
