"""Command line (typer + rich). Entry point ``parkmind = parkmind.cli.main:app``.

The CLI only parses arguments and calls the library; pictures are imported lazily, only by the
commands that draw. See docs/cli.md.
"""
