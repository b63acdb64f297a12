"""Run the app with uvicorn on a socket bound here, so the printed URL has the real port (also
for ``--port 0``, any free port)."""

from __future__ import annotations

import ipaddress
import socket
from dataclasses import replace
from typing import Callable

from parkmind.errors import ConfigError
from parkmind.web.app import LOOPBACK_NAMES, WebConfig, create_app


def is_loopback(host: str) -> bool:
    """Whether ``host`` names this machine only (127.0.0.0/8, ::1, localhost)."""
    if host.strip("[]") in ("localhost",):
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def bind(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port`` (ConfigError with the reason if it cannot be had)."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except socket.gaierror as exc:
        raise ConfigError(f"cannot resolve --host {host!r}: {exc.strerror}") from None
    family, kind, proto, _, address = infos[0]
    sock = socket.socket(family, kind, proto)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(address)
    except OSError as exc:
        sock.close()
        hint = "; pick another --port (0: any free port)" if exc.errno in (98, 48, 10048) else ""
        raise ConfigError(f"cannot listen on {host}:{port}: {exc.strerror}{hint}") from None
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def url_of(sock: socket.socket) -> str:
    host, port = sock.getsockname()[:2]
    return f"http://[{host}]:{port}/" if ":" in host else f"http://{host}:{port}/"


def serve(config: WebConfig, host: str = "127.0.0.1", port: int = 8765, *,
          announce: Callable[[str], None] = print, log_level: str = "warning") -> None:
    """Serve until interrupted (Ctrl-C). ``announce`` gets the URL once the socket listens."""
    import uvicorn

    sock = bind(host, port)
    if not is_loopback(host) and config.allowed_hosts == LOOPBACK_NAMES:
        config = replace(config, allowed_hosts=("*",))
    app = create_app(config)
    announce(url_of(sock))
    server = uvicorn.Server(uvicorn.Config(app, log_level=log_level, lifespan="on", timeout_graceful_shutdown=5))
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
