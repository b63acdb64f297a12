"""``parkmind evolve``: the offline knowledge self-evolution loop (paper §III-B) on a suite.

Only parses arguments and calls :func:`parkmind.evolve.evolve`. Progress goes to stderr (a rich
progress bar over the candidate budget with the verification runs and promotions so far, and
one line per event). Exit codes: 0 done; 2 bad input; 130 interrupted (every finished run and
candidate is on disk: rerun the same command with ``--resume``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from parkmind.bench.suite import SUITE_HELP

EXIT_OK, EXIT_INTERRUPTED = 0, 130


class _Bar:
    def __init__(self, console):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.progress = Progress(TextColumn("[bold]evolve"), BarColumn(), MofNCompleteColumn(),
                                 TextColumn("{task.fields[counts]}"), TimeElapsedColumn(), console=console)
        self.task = None
        self.last = ""

    def __call__(self, state) -> None:
        counts = (f"candidates, {state.runs} runs ({state.cached} cached, {state.skipped} skipped), "
                  f"[green]{state.promotions} promoted[/green], {state.solved}/{state.scenes} solved")
        if self.task is None:
            self.task = self.progress.add_task("evolve", total=max(1, state.budget), counts=counts)
        self.progress.update(self.task, completed=state.candidates, counts=counts)
        if state.message and state.message != self.last:
            self.last = state.message
            self.progress.console.print(state.message, highlight=False, markup=False)


def evolve_command(
    suite: str = typer.Option("train", "--suite", help=SUITE_HELP + " (default: the training suite)."),
    kb: Path = typer.Option(..., "--kb", help="The knowledge base to evolve (created if missing; updated at each "
                                              "promotion)."),
    work: Optional[Path] = typer.Option(None, "--work", help="Evolve folder (logs, run cache, versions); default "
                                                             "<kb>.evolve."),
    reviser: str = typer.Option("geometric", "--reviser", help="geometric (deterministic), openai, or module:attribute."),
    base_url: Optional[str] = typer.Option(None, "--base-url", help="--reviser openai: OpenAI-compatible server."),
    model: Optional[str] = typer.Option(None, "--model", help="--reviser openai: model name."),
    llm_timeout: float = typer.Option(60.0, "--llm-timeout", min=0.1, help="--reviser openai: seconds per request."),
    llm_retries: int = typer.Option(2, "--llm-retries", min=0, help="--reviser openai: retries of server faults."),
    decider: str = typer.Option("geometric", "--decider", help="The online decider the base is evolved for."),
    budget: int = typer.Option(40, "--budget", min=0, help="Offline budget: candidate deltas in all."),
    per_trigger: int = typer.Option(3, "--per-trigger", min=1, help="Candidates per failure, at most."),
    attempts: int = typer.Option(3, "--attempts", min=1, help="Planning attempts per online run."),
    run_budget: float = typer.Option(60.0, "--run-budget", min=0.001, help="Wall-clock budget per online run [s]."),
    planner: str = typer.Option("se-llm-ocp", "--planner", help="The online planner (se-llm-ocp, or module:attribute)."),
    executor: str = typer.Option("local", "--executor", help="local (process pool) or ray."),
    workers: Optional[int] = typer.Option(None, "--workers", min=0, help="Worker processes (0: in this process)."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help="Ray cluster address."),
    resume: bool = typer.Option(False, "--resume", help="Continue the evolution in --work where it stopped."),
) -> None:
    """Evolve a knowledge base from the failures of the online pipeline on SUITE (paper §III-B)."""
    from rich.console import Console

    from parkmind.bench import DeciderSpec, make_executor
    from parkmind.evolve import EvolveConfig, evolve
    from parkmind.evolve.revisers import make_reviser

    options = {}
    if reviser == "openai":
        options = dict(base_url=base_url, model=model, timeout=llm_timeout, max_retries=llm_retries)
    rev = make_reviser(reviser, **options)
    config = EvolveConfig(suite=suite, kb=str(kb), work=None if work is None else str(work), planner=planner,
                          decider=DeciderSpec(decider), attempts=attempts, budget=run_budget, candidates=budget,
                          per_trigger=per_trigger)
    ex = make_executor(executor, workers=workers, address=ray_address)
    console = Console(stderr=True)
    bar = _Bar(console)
    try:
        with bar.progress:
            summary = evolve(config, executor=ex, reviser=rev, resume=resume, progress=bar)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: finished runs and candidates are in {config.work_path}; rerun the same command "
                   "with --resume to continue", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    s = summary
    typer.echo(f"{s.knowledge.version}: {len(s.knowledge)} entries, {s.promotions} promotion(s) from {s.candidates} "
               f"candidate(s); solved {len(s.initial_solved)} -> {len(s.solved)} of {len(s.initial_solved) + len(s.initial_failed)} "
               f"({len(s.fixed)} failures fixed); {s.runs} runs, {s.cached} cached, {s.skipped} skipped; "
               f"{s.wall_time:.1f} s")
    typer.echo(f"wrote {kb} (versions and logs in {s.work})")
