"""A scripted OpenAI-compatible server on 127.0.0.1 for the LLM decider tests.

``ScriptedServer`` is a stdlib ``ThreadingHTTPServer`` in a daemon thread, bound to an ephemeral
port. Each POST to ``/v1/chat/completions`` records the request (path, headers, JSON body) and
answers with the next scripted :class:`Reply` (a chat.completion JSON body by default; HTTP
errors, a body that is not JSON, a body cut off before its Content-Length, or a hang; a hostile
server: the text ``{{bearer}}`` anywhere in a body is replaced by the request's bearer token). An empty
script answers 599 so that a test that sends more requests than it scripted fails loudly.
"""

from __future__ import annotations

import json
import socket
import threading
from collections import deque
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from parkmind.decision.llm import OpenAIDecider, RetryPolicy
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset

FAKE_KEY = "sk-test-PARKMIND-fake-key-0123456789abcdef"
MODEL = "scripted-model"
FAST_RETRY = RetryPolicy(max_retries=2, backoff_initial=0.01, backoff_factor=2.0, backoff_max=0.05)


@dataclass
class Reply:
    status: int = 200
    body: object = None  # dict -> JSON, str/bytes -> raw
    headers: dict = field(default_factory=dict)
    action: str = "send"  # "send" | "hang" | "truncate"


def completion(content: str | None, *, finish_reason: str = "stop", refusal: str | None = None,
               usage: dict | None = None) -> Reply:
    message = {"role": "assistant", "content": content}
    if refusal is not None:
        message["refusal"] = refusal
    body = {
        "id": "chatcmpl-test", "object": "chat.completion", "created": 0, "model": MODEL,
        "choices": [{"index": 0, "message": message, "finish_reason": finish_reason}],
        "usage": usage or {"prompt_tokens": 1200, "completion_tokens": 80, "total_tokens": 1280},
    }
    return Reply(body=body)


def plan_reply(segments: list[dict], **kw) -> Reply:
    return completion(json.dumps({"segments": segments}), **kw)


def error_reply(status: int, message: str, *, param: str | None = None, headers: dict | None = None) -> Reply:
    return Reply(status=status, body={"error": {"message": message, "type": "invalid_request_error", "param": param,
                                                "code": None}}, headers=headers or {})


class ScriptedServer:
    def __init__(self):
        self.script: deque[Reply] = deque()
        self.requests: list[dict] = []
        self.release = threading.Event()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):  # noqa: N802 - http.server API
                n = int(self.headers.get("content-length") or 0)
                raw = self.rfile.read(n)
                try:
                    body = json.loads(raw)
                except ValueError:
                    body = raw.decode("utf-8", "replace")
                server.requests.append({"path": self.path, "headers": {k.lower(): v for k, v in self.headers.items()},
                                        "json": body})
                reply = server.script.popleft() if server.script else Reply(599, {"error": {"message": "script empty"}})
                if reply.action == "hang":
                    server.release.wait(10.0)
                    return
                data = reply.body if isinstance(reply.body, bytes) else (
                    reply.body.encode() if isinstance(reply.body, str) else json.dumps(reply.body).encode())
                token = server.requests[-1]["headers"].get("authorization", "").removeprefix("Bearer ")
                data = data.replace(b"{{bearer}}", json.dumps(token)[1:-1].encode())
                self.send_response(reply.status)
                self.send_header("Content-Type", "application/json")
                length = len(data) + (400 if reply.action == "truncate" else 0)
                self.send_header("Content-Length", str(length))
                for k, v in reply.headers.items():
                    self.send_header(k, v)
                self.end_headers()
                self.wfile.write(data)
                self.wfile.flush()
                self.close_connection = True

            def log_message(self, *args):  # keep test output clean
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.02}, daemon=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def push(self, *replies: Reply) -> None:
        self.script.extend(replies)

    def user_text(self, k: int = -1) -> str:
        """The text of the user message of request ``k``."""
        content = self.requests[k]["json"]["messages"][1]["content"]
        return content if isinstance(content, str) else "".join(p.get("text", "") for p in content)

    def start(self):
        self.thread.start()
        return self

    def stop(self):
        self.release.set()
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture(autouse=True)
def _local_only(monkeypatch):
    """No proxy for 127.0.0.1, and no real API key leaking in from the environment."""
    for var in ("HTTP_PROXY", "HTTPS_PROXY", "ALL_PROXY", "http_proxy", "https_proxy", "all_proxy",
                "OPENAI_API_KEY", "PARKMIND_API_KEY", "OPENAI_BASE_URL", "OPENAI_ORG_ID", "OPENAI_PROJECT_ID"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("NO_PROXY", "127.0.0.1,localhost")


@pytest.fixture
def server():
    s = ScriptedServer().start()
    yield s
    s.stop()


@pytest.fixture
def closed_port_url():
    """A URL on 127.0.0.1 where nothing listens (connection refused)."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    sock.close()
    return f"http://127.0.0.1:{port}/v1"


@pytest.fixture(scope="session")
def scene() -> Scene:
    """30 x 12 m lot, one 4 x 3 m obstacle at the bottom, drive 19 m straight ahead."""
    return Scene.build(
        name="llm-test", family="test", description="drive along a lane past a kerb block",
        workspace=[[0, 0], [30, 0], [30, 12], [0, 12]], obstacles=[[[12, 0], [16, 0], [16, 3], [12, 3]]],
        start=[3, 6, 0], goal=[22, 6, 0], vehicle=vehicle_preset("sedan"),
    )


@pytest.fixture(scope="session")
def far_scene() -> Scene:
    """The same task 500 km from the world origin (local frame shifted)."""
    ox, oy = 500000.0, 200000.0
    return Scene.build(
        name="llm-far", family="test",
        workspace=[[ox, oy], [ox + 30, oy], [ox + 30, oy + 12], [ox, oy + 12]],
        obstacles=[[[ox + 12, oy], [ox + 16, oy], [ox + 16, oy + 3], [ox + 12, oy + 3]]],
        start=[ox + 3, oy + 6, 0], goal=[ox + 22, oy + 6, 0], vehicle=vehicle_preset("sedan"),
    )


GOOD = [{"anchor": [12.0, 7.0, 0.0], "mode": "forward", "rationale": "pass the kerb block"},
        {"anchor": [22.0, 6.0, 0.0], "mode": "forward", "rationale": "settle on the goal"}]


@pytest.fixture
def make_decider(server):
    def make(url: str | None = None, **kw) -> OpenAIDecider:
        kw.setdefault("api_key", FAKE_KEY)
        kw.setdefault("image", False)
        kw.setdefault("timeout", 2.0)
        kw.setdefault("retry", FAST_RETRY)
        return OpenAIDecider(url or server.url, MODEL, **kw)

    return make


@pytest.fixture(scope="session")
def sx():
    """The script helpers (tests cannot import conftest under --import-mode=importlib)."""
    from types import SimpleNamespace

    return SimpleNamespace(Reply=Reply, completion=completion, plan=plan_reply, error=error_reply, GOOD=GOOD,
                           FAKE_KEY=FAKE_KEY, MODEL=MODEL, FAST_RETRY=FAST_RETRY)
