"""`parkmind serve`: prints the URL it listens on (loopback by default) and answers; bad options
and a missing web extra are one-line errors with exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys
import urllib.request

import pytest
from typer.testing import CliRunner

from parkmind.cli.main import app

runner = CliRunner()


def test_serve_prints_its_url_and_answers(tmp_path):
    pytest.importorskip("uvicorn")
    proc = subprocess.Popen([sys.executable, "-m", "parkmind", "serve", "--port", "0", "--runs-dir", str(tmp_path / "runs")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.startswith("parkmind serving at http://127.0.0.1:"), line + proc.stderr.read()
        url = line.split(" at ", 1)[1].split(" ", 1)[0]
        with urllib.request.urlopen(url + "api/health", timeout=30) as answer:
            assert json.loads(answer.read())["ok"] is True
        assert (tmp_path / "runs").is_dir()
    finally:
        proc.terminate()
        proc.wait(30)
        proc.stdout.close()
        proc.stderr.close()


def test_bad_options_are_one_line_errors(tmp_path):
    res = runner.invoke(app, ["serve", "--tpcap-dir", str(tmp_path / "nope")])
    assert res.exit_code == 2 and "no such folder" in res.output
    bad_kb = tmp_path / "kb.json"
    bad_kb.write_text("[1]")
    res = runner.invoke(app, ["serve", "--kb", str(bad_kb)])
    assert res.exit_code == 2 and res.output.startswith("error: ")
    res = runner.invoke(app, ["serve", "--kb", "nothing-like-this"])
    assert res.exit_code == 2 and "neither a knowledge-base file" in res.output


def test_a_port_in_use_is_a_one_line_error(tmp_path):
    pytest.importorskip("uvicorn")
    from parkmind.web.server import bind

    sock = bind("127.0.0.1", 0)
    try:
        port = sock.getsockname()[1]
        res = runner.invoke(app, ["serve", "--port", str(port), "--runs-dir", str(tmp_path)])
        assert res.exit_code == 2 and f"cannot listen on 127.0.0.1:{port}" in res.output
    finally:
        sock.close()


def test_without_the_web_extra_it_says_how_to_install_it(monkeypatch):
    for name in [m for m in sys.modules if m == "parkmind.web" or m.startswith("parkmind.web.")]:
        monkeypatch.delitem(sys.modules, name)
    for name in ["starlette", *[m for m in sys.modules if m.startswith("starlette.")]]:
        monkeypatch.setitem(sys.modules, name, None)  # `import starlette...` raises ImportError
    res = runner.invoke(app, ["serve", "--port", "0"])
    assert res.exit_code == 2 and "pip install 'parkmind[web]'" in res.output and "starlette" in res.output
