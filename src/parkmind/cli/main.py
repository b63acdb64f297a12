"""The ``parkmind`` command: a typer app whose sub-apps only parse arguments and call the library.

Error policy, in one place (:class:`ParkmindGroup`): any :class:`~parkmind.errors.ParkmindError`
or :class:`OSError` raised by a command becomes one line ``error: <message>`` on stderr and exit
code 2 (the code click uses for usage errors), never a traceback. Other exceptions are bugs and
keep their traceback. Sub-apps are registered with ``app.add_typer(sub_app, name=...)``; commands
of every sub-app run inside the root group, so they all get this policy without a decorator.
"""

from __future__ import annotations

import errno
from typing import Any

import typer
from typer.core import TyperGroup

from parkmind import __version__
from parkmind.cli.scenes import scenes_app
from parkmind.errors import ParkmindError, error_text

EXIT_USER_ERROR = 2  # exit code for bad input, unreadable/unwritable files and usage errors


def error_line(exc: BaseException) -> str:
    """The one-line message shown for ``exc`` (:func:`parkmind.errors.error_text`, after ``error: ``)."""
    return "error: " + error_text(exc)


class ParkmindGroup(TyperGroup):
    """Root command group: turns domain and I/O errors into ``error: ...`` and exit code 2."""

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except ParkmindError as exc:
            self._fail(ctx, exc)
        except OSError as exc:
            if exc.errno == errno.EPIPE:  # output piped into `head`: let click handle it quietly
                raise
            self._fail(ctx, exc)

    @staticmethod
    def _fail(ctx: Any, exc: BaseException) -> None:
        typer.echo(error_line(exc), err=True)
        ctx.exit(EXIT_USER_ERROR)


app = typer.Typer(
    cls=ParkmindGroup,
    name="parkmind",
    help="Narrow-space parking: scenes, plans, OCP solves and benchmarks.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_show_locals=False,
    context_settings={"help_option_names": ["-h", "--help"]},
    rich_markup_mode=None,  # plain click help: faster, and units such as [s] and [x, y, theta] are not markup
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"parkmind {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Narrow-space parking: scenes, plans, OCP solves and benchmarks."""


app.add_typer(scenes_app, name="scenes")

from parkmind.cli.solve import solve_command, validate_command  # noqa: E402

app.command("solve")(solve_command)
app.command("validate")(validate_command)

from parkmind.cli.plan import plan_command  # noqa: E402

app.command("plan")(plan_command)

from parkmind.cli.simulate import simulate_command  # noqa: E402

app.command("simulate")(simulate_command)

from parkmind.cli.bench import bench_command, report_command  # noqa: E402

app.command("bench")(bench_command)
app.command("report")(report_command)

from parkmind.cli.knowledge import kb_app  # noqa: E402

app.add_typer(kb_app, name="kb")

from parkmind.cli.evolve import evolve_command  # noqa: E402

app.command("evolve")(evolve_command)

from parkmind.cli.serve import serve_command  # noqa: E402

app.command("serve")(serve_command)
