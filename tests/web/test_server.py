"""Loopback detection and the listening socket of `parkmind serve`."""

from __future__ import annotations

import pytest

pytest.importorskip("uvicorn")

from parkmind.errors import ConfigError  # noqa: E402
from parkmind.web.server import bind, is_loopback, url_of  # noqa: E402


@pytest.mark.parametrize(("host", "loopback"), [("127.0.0.1", True), ("127.1.2.3", True), ("localhost", True),
                                                 ("::1", True), ("[::1]", True), ("0.0.0.0", False),
                                                 ("192.168.1.5", False), ("example.org", False)])
def test_is_loopback(host, loopback):
    assert is_loopback(host) is loopback


def test_bind_gives_the_real_port_and_clear_errors():
    sock = bind("127.0.0.1", 0)
    try:
        url = url_of(sock)
        assert url.startswith("http://127.0.0.1:") and url.endswith("/") and int(url.split(":")[2][:-1]) > 0
    finally:
        sock.close()
    with pytest.raises(ConfigError, match="cannot resolve --host"):
        bind("no-such-host.invalid", 0)
