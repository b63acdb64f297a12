"""Shared pytest configuration.

Hypothesis profiles: ``default`` explores new examples on every run (as a developer wants);
``ci`` (``HYPOTHESIS_PROFILE=ci``, set by ``.ci/run``) is derandomized, so CI is repeatable and
a failure reproduces on any machine with the same command.
"""

import os
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture
def toy_deciders(monkeypatch):
    """Make ``toy_deciders:<name>`` (tests/decision/toy_deciders.py) importable here and in worker processes."""
    monkeypatch.syspath_prepend(str(Path(__file__).parent / "decision"))
    return "toy_deciders"
