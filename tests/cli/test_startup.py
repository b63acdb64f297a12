"""Start-up cost: `parkmind --help` and the help of the commands do not import the heavy libraries
(the commands import the library when they run; packages export names lazily, PEP 562). Checked
through ``sys.modules`` in a fresh interpreter, not by timing (benchmarks/startup.py times it)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("casadi", "matplotlib", "ray", "openai", "starlette", "uvicorn", "shapely", "scipy", "ompl")

PROBE = """
import json, sys
from parkmind.cli.main import app
try:
    app({argv!r}, prog_name="parkmind")
except SystemExit:
    pass
print(json.dumps(sorted(m for m in sys.modules if m.split(".")[0] in {heavy!r})))
"""


def imported_after(argv: list[str]) -> list[str]:
    """Top-level heavy modules in ``sys.modules`` after ``parkmind ARGV`` in a fresh interpreter."""
    code = PROBE.format(argv=argv, heavy=set(HEAVY))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    return sorted({name.split(".")[0] for name in json.loads(done.stdout.strip().splitlines()[-1])})


@pytest.mark.parametrize("argv", [["--help"], ["plan", "--help"], ["scenes", "--help"], ["bench", "--help"],
                                  ["--version"]])
def test_help_imports_no_heavy_library(argv):
    assert imported_after(argv) == []


def test_import_parkmind_is_cheap():
    code = ("import json, sys, parkmind; parkmind.ParkmindError; "
            f"print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in {set(HEAVY) | {'numpy'}!r})))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert json.loads(done.stdout) == []


def test_lazy_exports_resolve():
    """Every name a package exports lazily resolves to the object of its module (and the probe
    above is not vacuous: the names exist)."""
    import importlib

    for package in ("parkmind", "parkmind.ocp", "parkmind.geometry", "parkmind.io", "parkmind.bench",
                    "parkmind.control", "parkmind.planning", "parkmind.search", "parkmind.validation",
                    "parkmind.knowledge", "parkmind.plan", "parkmind.scene", "parkmind.evolve"):
        module = importlib.import_module(package)
        for name in module.__all__:
            assert getattr(module, name) is not None, (package, name)
            assert name in dir(module)
        with pytest.raises(AttributeError):
            getattr(module, "no_such_name")  # noqa: B009 - the lookup is what is tested


def test_plan_does_not_import_pictures_or_llm_client():
    """`parkmind plan` with the embedded decider and no picture needs neither matplotlib nor openai."""
    assert set(imported_after(["plan", "bay-reverse-01", "--budget", "30"])).isdisjoint(
        {"matplotlib", "openai", "ray", "starlette", "uvicorn"})
