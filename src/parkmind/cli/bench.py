"""``parkmind bench`` (run the paper's evaluation protocol on a suite) and ``parkmind report``
(rebuild tables, figures and report.html of a benchmark folder from its records).

The commands only parse arguments and call :func:`parkmind.bench.run_bench` /
:func:`parkmind.bench.build_outputs`. Progress goes to stderr (a rich progress bar with the
validated / failed / crashed counts so far and an ETA, and one line per finished run).

Exit codes: 0 the benchmark completed (planning failures are results, not errors); 1 it
completed but some run crashed (an exception, recorded with its traceback); 2 bad input;
130 interrupted by Ctrl-C (the finished runs are on disk; ``--resume`` finishes the rest).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from parkmind.bench.suite import SUITE_HELP

EXIT_OK, EXIT_CRASHED, EXIT_INTERRUPTED = 0, 1, 130
DEFAULT_PLANNERS = "hybrid-astar,direct-ocp,ha-ocp,smc-ocp,se-llm-ocp"


def _names(text: str) -> tuple[str, ...]:
    return tuple(p.strip() for p in text.split(",") if p.strip())


def _wrote(o) -> str:
    table2 = "" if o.table2_md is None else f", {o.table2_md}, {o.table2_csv}"
    return f"wrote {o.table_md}, {o.table_csv}{table2}, {o.report} ({len(o.figures)} figures)"


def _run_line(record: dict) -> str:
    cost = (record.get("cost") or {}).get("wall_time")
    what = record.get("outcome")
    if what == "crashed":
        err = record.get("error") or {}
        what = f"[red]crashed[/red] in {err.get('stage')}: {err.get('type')}: {str(err.get('message'))[:160]}"
    else:
        p, x = record.get("planning") or {}, record.get("execution")
        what = ("[green]validated[/green]" if p.get("success") else f"[yellow]{p.get('status')}[/yellow]")
        if x is not None:
            what += f", closed loop {'[green]' if x.get('success') else '[red]'}{x.get('status')}[/]"
    tail = "" if cost is None else f" [dim]({cost:.1f} s)[/dim]"
    run = f" run {record['run_index']}" if record.get("run_index") else ""
    return f"{record['method']} {record['scene_id']}{run}: {what}{tail}"


class _Progress:
    """The rich progress bar fed by ``run_bench``'s progress callback."""

    def __init__(self, console):
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.progress = Progress(
            TextColumn("[bold]bench"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[counts]}"),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), console=console, transient=False)
        self.task = None
        self.tally = None

    def __call__(self, tally, record) -> None:
        self.tally = tally
        counts = (f"[green]✓ {tally.validated}[/green] [yellow]✗ {tally.failed}[/yellow] "
                  f"[red]crashed {tally.crashed}[/red]" + (f" CL ✓ {tally.cl_success}" if tally.cl_success else ""))
        if self.task is None:
            if tally.skipped:
                self.progress.console.print(f"resume: {tally.skipped} of {tally.total} runs already recorded, skipped")
            self.task = self.progress.add_task("bench", total=tally.total - tally.skipped, counts=counts)
            return
        if record is not None:
            self.progress.console.print(_run_line(record), highlight=False)
        self.progress.update(self.task, completed=tally.done - tally.skipped, counts=counts)


def bench_command(
    suite: str = typer.Option("builtin", "--suite", help=SUITE_HELP + "."),
    planners: str = typer.Option(DEFAULT_PLANNERS, "--planners",
                                 help="Comma-separated: se-llm-ocp, hybrid-astar, direct-ocp, ha-ocp, smc-ocp "
                                      "(or module:attribute of your own planner)."),
    decider: str = typer.Option("geometric", "--decider", help="Decider of se-llm-ocp: geometric, openai, replay or module:Class."),
    base_url: Optional[str] = typer.Option(None, "--base-url", help="OpenAI-compatible server (--decider openai)."),
    model: Optional[str] = typer.Option(None, "--model", help="Model name on that server."),
    image: bool = typer.Option(True, "--image/--no-image", help="Attach the scene picture to the decision prompt."),
    transcript: Optional[Path] = typer.Option(None, "--transcript",
                                              help="--decider replay: one transcript, or the transcripts/ folder of "
                                                   "an earlier openai benchmark."),
    llm_timeout: Optional[float] = typer.Option(None, "--llm-timeout", min=0.001,
                                                help="Timeout of one LLM request in seconds (--decider openai; default "
                                                     "60, cut to the time left)."),
    llm_retries: Optional[int] = typer.Option(None, "--llm-retries", min=0,
                                              help="Retries of an LLM server fault (--decider openai; default 3)."),
    runs: int = typer.Option(3, "--runs", min=1, help="Runs per scene for a stochastic decider (openai)."),
    attempts: int = typer.Option(3, "--attempts", min=1, help="Planning attempts per se-llm-ocp run."),
    kb: str = typer.Option("shipped", "--kb", help="Knowledge base fixed for the benchmark: a JSON file, `shipped` "
                                                   "(the evolved base that ships with parkmind, default) or `empty`."),
    ablations: str = typer.Option("", "--ablations",
                                  help="Table II: comma-separated se-llm-ocp variants run besides the full method: "
                                       "no-knowledge (the empty knowledge base instead of --kb), no-feedback, "
                                       "no-soft-constraints."),
    simulate: bool = typer.Option(False, "--simulate", help="Execute validated plans in closed loop (Stanley-PID)."),
    budget: float = typer.Option(60.0, "--budget", min=0.001, help="Wall-clock planning budget per run [s]."),
    executor: str = typer.Option("local", "--executor", help="local (process pool) or ray."),
    workers: Optional[int] = typer.Option(None, "--workers", min=0,
                                          help="Worker processes (default: one per core; 0: run in this process). "
                                               "With --executor ray and no --ray-address: CPUs of the local Ray."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help="Ray cluster address (default: a local Ray)."),
    fresh_workers: bool = typer.Option(True, "--fresh-workers/--reuse-workers",
                                       help="A fresh worker process per run (default), or reuse workers (NLP caches "
                                            "kept between runs)."),
    out: Path = typer.Option(Path("bench"), "--out", "-o", help="Output folder (records, tables, figures, report)."),
    resume: bool = typer.Option(False, "--resume", help="Skip the runs already recorded in --out."),
    retry_crashed: bool = typer.Option(False, "--retry-crashed", help="With --resume: run crashed runs again."),
    figures: bool = typer.Option(True, "--figures/--no-figures", help="Per-scene figures in the report."),
) -> None:
    """Benchmark planners on a suite (paper §IV protocol): records, Table I (and II), figures, report.html."""
    from rich.console import Console

    from parkmind.bench import BenchConfig, DeciderSpec, make_executor, run_bench

    config = BenchConfig(
        suite=suite, planners=_names(planners), ablations=_names(ablations),
        decider=DeciderSpec(decider, base_url=base_url, model=model, image=image,
                            transcript=None if transcript is None else str(transcript),
                            timeout=llm_timeout, retries=llm_retries),
        runs=runs, simulate=simulate, budget=budget, attempts=attempts, kb=kb)
    config.check()
    ex = make_executor(executor, workers=workers, address=ray_address, fresh_workers=fresh_workers)
    console = Console(stderr=True)
    bar = _Progress(console)
    try:
        with bar.progress:
            summary = run_bench(config, out, executor=ex, resume=resume, retry_crashed=retry_crashed,
                                progress=bar, figures=figures)
    except KeyboardInterrupt:
        done = 0 if bar.tally is None else bar.tally.done - bar.tally.skipped
        typer.echo(f"interrupted: {done} finished run(s) of this invocation are in {out / 'records.jsonl'}; "
                   "rerun the same command with --resume to finish", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    for planner, ids in summary.refused.items():
        typer.echo(f"{planner}: does not support the vehicle of {len(ids)} scene(s) ({', '.join(ids[:4])}"
                   f"{', ...' if len(ids) > 4 else ''}); not run")
    t = summary.tally
    typer.echo(f"{t.done} runs ({t.skipped} resumed): {t.validated} validated, {t.failed} failed, {t.crashed} crashed"
               + (f", {t.cl_success} closed-loop successes" if simulate else "")
               + f"; {summary.wall_time:.1f} s")
    if summary.outputs is not None:
        typer.echo(_wrote(summary.outputs))
    raise typer.Exit(EXIT_CRASHED if t.crashed else EXIT_OK)


def report_command(
    folder: Path = typer.Argument(..., help="A folder written by `parkmind bench --out`."),
    figures: bool = typer.Option(True, "--figures/--no-figures", help="Per-scene figures in the report."),
) -> None:
    """Rebuild table1.md, table1.csv (table2.* with ablations), figures and report.html of FOLDER from its records."""
    from parkmind.bench import build_outputs

    o = build_outputs(folder, figures=figures)
    if o.truncated:
        typer.echo("note: the last record line was cut off (a run interrupted while writing) and is ignored", err=True)
    typer.echo(f"{o.records} records: {_wrote(o)}")
