"""Shared fixtures of the benchmark tests: three small built-in scenes, Hybrid A* only."""

from pathlib import Path

import pytest

SMALL_SUITE = "angled-01,garage-01,bay-reverse-01"  # Hybrid A* solves each in < 0.1 s
HERE = Path(__file__).parent


@pytest.fixture
def small_suite():
    return SMALL_SUITE


@pytest.fixture
def fake_planners(monkeypatch):
    """Make ``fake_planners:<name>`` importable here and in worker processes."""
    monkeypatch.syspath_prepend(str(HERE))
    return "fake_planners"
