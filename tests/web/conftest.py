"""A real parkmind web server on 127.0.0.1 (uvicorn in a thread, any free port) for the API and
page tests, and a small HTTP client (urllib, no extra dependency)."""

from __future__ import annotations

import json
import os
import threading
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import pytest

if os.environ.get("PARKMIND_REQUIRE_BROWSER"):  # CI: the web extra must be installed, never skip
    import starlette  # noqa: F401
    import uvicorn  # noqa: F401
pytest.importorskip("starlette", reason="the web extra is not installed: pip install -e '.[web]'")
pytest.importorskip("uvicorn", reason="the web extra is not installed: pip install -e '.[web]'")

# A small TPCAP case (x0, y0, th0, xf, yf, thf, m, n_1, vertices): start and goal beside one box.
TPCAP_CASE = "0,0,0,12,0,0,1,4,5,3,7,3,7,5,5,5\n"


@dataclass
class Answer:
    status: int
    headers: dict
    body: bytes

    def json(self):
        return json.loads(self.body.decode("utf-8"))


@dataclass
class Server:
    url: str
    runs_dir: Path
    tpcap_dir: Path

    def call(self, method: str, path: str, body=None, *, raw: bytes | None = None, content_type: str | None = "application/json",
             headers: dict | None = None, timeout: float = 120.0) -> Answer:
        data = raw if raw is not None else (None if body is None else json.dumps(body).encode("utf-8"))
        request = urllib.request.Request(self.url.rstrip("/") + path, data=data, method=method)
        if data is not None and content_type:
            request.add_header("Content-Type", content_type)
        for key, value in (headers or {}).items():
            request.add_header(key, value)
        try:
            with urllib.request.urlopen(request, timeout=timeout) as response:
                return Answer(response.status, dict(response.headers), response.read())
        except urllib.error.HTTPError as exc:
            return Answer(exc.code, dict(exc.headers), exc.read())

    def get(self, path: str, **kw) -> Answer:
        return self.call("GET", path, **kw)

    def post(self, path: str, body=None, **kw) -> Answer:
        return self.call("POST", path, body if body is not None else {}, **kw)

    def wait(self, run_id: str, timeout: float = 300.0) -> dict:
        """The run's JSON once it has finished."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            info = self.get(f"/api/runs/{run_id}").json()
            if info["state"] in ("done", "failed", "cancelled", "interrupted"):
                return info
            time.sleep(0.2)
        raise AssertionError(f"run {run_id} did not finish within {timeout} s")


def start_server(runs_dir: Path, tpcap_dir: Path | None, workers: int = 2, **config):
    import uvicorn

    from parkmind.web.app import WebConfig, create_app
    from parkmind.web.server import bind, url_of

    app = create_app(WebConfig(runs_dir=runs_dir, tpcap_dir=tpcap_dir, workers=workers, **config))
    sock = bind("127.0.0.1", 0)
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", lifespan="on"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, name="parkmind-test-server", daemon=True)
    thread.start()
    deadline = time.monotonic() + 60
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the test server did not start")
        time.sleep(0.05)
    return server, thread, sock, url_of(sock)


def stop_server(server, thread, sock) -> None:
    server.should_exit = True
    thread.join(30)
    sock.close()


@pytest.fixture(scope="session")
def web(tmp_path_factory) -> Server:
    runs_dir = tmp_path_factory.mktemp("runs")
    tpcap_dir = tmp_path_factory.mktemp("tpcap")
    (tpcap_dir / "Case1.csv").write_text(TPCAP_CASE, encoding="utf-8")
    (tpcap_dir / "notes.txt").write_text("not a case", encoding="utf-8")
    server, thread, sock, url = start_server(runs_dir, tpcap_dir)
    yield Server(url, runs_dir, tpcap_dir)
    stop_server(server, thread, sock)


@pytest.fixture()
def small_web(tmp_path) -> Server:
    """A second server whose request bodies may be 4000 bytes at most."""
    server, thread, sock, url = start_server(tmp_path / "runs", None, workers=1, max_body=4000)
    yield Server(url, tmp_path / "runs", tmp_path)
    stop_server(server, thread, sock)


@pytest.fixture(scope="session")
def bay(web) -> dict:
    """bay-reverse-01 as scene JSON (from the server)."""
    return web.get("/api/scenes/builtin/bay-reverse-01").json()["scene"]
