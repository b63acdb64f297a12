"""Fixtures of the evolve tests: the knowledge-gated fake planner (``gated_planners``), a small
suite of real scenes, and the scripted OpenAI-compatible server of the LLM decider tests."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent
# angled-01, garage-01, bay-reverse-01 validate with any base; garage-04 and dead-end-04 only with a fix
SUITE = "angled-01,garage-04,garage-01,bay-reverse-01,dead-end-04"


def _llm_conftest():
    spec = importlib.util.spec_from_file_location("llm_server_conftest", HERE.parent / "decision" / "llm" / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while the class is made
    spec.loader.exec_module(module)
    return module


LLM = _llm_conftest()


@pytest.fixture
def gated(monkeypatch):
    """Make ``gated_planners:gated`` importable here and in worker processes."""
    monkeypatch.syspath_prepend(str(HERE))
    return "gated_planners:gated"


@pytest.fixture
def suite():
    return SUITE


@pytest.fixture
def llm_server(monkeypatch):
    for var in ("HTTP_PROXY", "HTTPS_PROXY", "ALL_PROXY", "http_proxy", "https_proxy", "all_proxy",
                "OPENAI_API_KEY", "PARKMIND_API_KEY"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("NO_PROXY", "127.0.0.1,localhost")
    server = LLM.ScriptedServer().start()
    yield server
    server.stop()


@pytest.fixture(scope="session")
def llm():
    """The scripted server's reply helpers (``completion``, ``Reply``)."""
    return LLM
