"""The ASGI application of ``parkmind serve``: the page (``/``, ``/static``), the API (``/api``,
:mod:`parkmind.web.api`) and the error policy: a :class:`~parkmind.errors.ParkmindError` that a
handler did not answer itself is a 422 with its one-line message; anything else is a 500 whose
body says only that the server log has the details (the traceback goes to the log, never to the
client)."""

from __future__ import annotations

import logging
from contextlib import asynccontextmanager
from dataclasses import dataclass
from pathlib import Path

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import FileResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from parkmind.errors import ParkmindError
from parkmind.web import catalog
from parkmind.web.api import ApiError, ApiState, domain_error, error_response, routes
from parkmind.web.runs import RunManager

log = logging.getLogger("parkmind.web")
STATIC = Path(__file__).parent / "static"
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1", "[::1]")
MAX_BODY = 64 * 2**20  # [bytes] largest request body (a scene upload or a result sent back for a picture)


@dataclass(frozen=True)
class WebConfig:
    """Settings of the app: where runs are written, the TPCAP folder offered by the page, how many
    runs execute at once, a knowledge-base file ``se-llm-ocp`` runs may use (and use by default)
    besides ``shipped`` and ``empty``, and the host names requests may use (the DNS-rebinding
    guard; ``("*",)`` accepts any)."""

    runs_dir: Path
    tpcap_dir: Path | None = None
    workers: int = 2
    knowledge: str = "shipped"  # the default knowledge base: shipped, empty or a file (parkmind serve --kb)
    allowed_hosts: tuple[str, ...] = LOOPBACK_NAMES
    max_body: int = MAX_BODY
    start_method: str | None = None  # multiprocessing start method (default: forkserver, else spawn)


async def _index(request: Request) -> FileResponse:
    return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-cache"})


async def _api_error(request: Request, exc: ApiError):
    return error_response(exc.status, exc.message, **exc.extra)


async def _domain_error(request: Request, exc: ParkmindError):
    err = domain_error(exc)
    return error_response(err.status, err.message, **err.extra)


async def _http_error(request: Request, exc: HTTPException):
    messages = {404: f"no such page or endpoint: {request.url.path}; the API is documented in docs/web.md",
                405: f"{request.method} is not allowed on {request.url.path}"}
    return error_response(exc.status_code, messages.get(exc.status_code, exc.detail), type="HTTPError")


async def _internal_error(request: Request, exc: Exception):
    log.error("internal error on %s %s", request.method, request.url.path, exc_info=exc)
    return error_response(500, f"internal error ({type(exc).__name__}); the server log has the details",
                          type="InternalError")


def create_app(config: WebConfig) -> Starlette:
    """The app for ``config``; its lifespan starts and stops the :class:`RunManager`."""
    runs = RunManager(config.runs_dir, workers=config.workers, start_method=config.start_method)

    @asynccontextmanager
    async def lifespan(app: Starlette):
        runs.start()
        try:
            yield
        finally:
            runs.shutdown()

    app = Starlette(
        routes=[Route("/", _index, methods=["GET"]), *routes,
                Mount("/static", app=StaticFiles(directory=STATIC), name="static")],
        middleware=[Middleware(TrustedHostMiddleware, allowed_hosts=list(config.allowed_hosts))],
        exception_handlers={ApiError: _api_error, ParkmindError: _domain_error, HTTPException: _http_error,
                            Exception: _internal_error},
        lifespan=lifespan,
    )
    app.state.api = ApiState(runs=runs, tpcap_dir=config.tpcap_dir, max_body=config.max_body,
                             knowledge=catalog.knowledge_choices(config.knowledge))
    return app
