"""``parkmind serve``: the local web app (draw a scene, plan it, watch the maneuver; docs/web.md).

Only parses the options and calls :func:`parkmind.web.server.serve`; the web layer needs the
``web`` extra (Starlette, uvicorn).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Optional

import typer

from parkmind.errors import ConfigError


def default_runs_dir() -> Path:
    """``$XDG_CACHE_HOME/parkmind/runs`` (``~/.cache/parkmind/runs`` without the variable)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "parkmind" / "runs"


def serve_command(
    host: str = typer.Option("127.0.0.1", "--host", help="Interface to listen on (loopback by default; the server "
                                                          "has no authentication)."),
    port: int = typer.Option(8765, "--port", min=0, max=65535, help="TCP port (0: any free port)."),
    runs_dir: Optional[Path] = typer.Option(None, "--runs-dir", help="Where runs are written (default: "
                                                                     "~/.cache/parkmind/runs)."),
    tpcap_dir: Optional[Path] = typer.Option(None, "--tpcap-dir", help="Folder of TPCAP case CSVs the page offers."),
    workers: int = typer.Option(2, "--workers", min=1, help="Planning runs executed at once (each in its own "
                                                            "process); more wait in a queue."),
    kb: str = typer.Option("shipped", "--kb", help="Default knowledge base of se-llm-ocp runs: a JSON file, `shipped` "
                                                   "(default) or `empty`; the page offers it, `shipped` and `empty`."),
    open_browser: bool = typer.Option(False, "--open", help="Open the page in the default browser."),
) -> None:
    """Serve the web app: open, edit and validate a scene, plan it with live progress, animate the result."""
    try:
        from parkmind.web.app import WebConfig
        from parkmind.web.server import is_loopback, serve
    except ImportError as exc:
        raise ConfigError(f"parkmind serve needs the web extra ({exc.name} is missing): pip install 'parkmind[web]' "
                          "(./dev install does)") from None
    if tpcap_dir is not None and not tpcap_dir.is_dir():
        raise ConfigError(f"--tpcap-dir {tpcap_dir}: no such folder")
    from parkmind.knowledge.store import NAMES, resolve_knowledge

    resolve_knowledge(kb)  # a bad file is an error now, not in every run
    kb = kb if kb in NAMES else str(Path(kb).resolve())
    config = WebConfig(runs_dir=runs_dir or default_runs_dir(), tpcap_dir=tpcap_dir, workers=workers, knowledge=kb)

    def announce(url: str) -> None:
        typer.echo(f"parkmind {'serving' if is_loopback(host) else 'serving WITHOUT authentication'} at {url} "
                   f"(runs in {config.runs_dir}; Ctrl-C stops)", err=False)
        if open_browser:
            import webbrowser

            webbrowser.open(url)

    serve(config, host, port, announce=announce)
