import os
import sys

import pytest

from parkmind.bench import (
    BenchConfig,
    InlineExecutor,
    LocalExecutor,
    make_executor,
    read_records,
    run_bench,
    stable_view,
)
from parkmind.bench.executors import RAY_MISSING, RayExecutor
from parkmind.bench.records import RECORDS_FILE
from parkmind.errors import ConfigError


def _sweep(small_suite, out, executor):
    """A 3-scene Hybrid A* sweep (deterministic) with closed loop; records by run key."""
    config = BenchConfig(suite=small_suite, planners=("hybrid-astar",), simulate=True)
    summary = run_bench(config, out, executor=executor, report=False)
    assert summary.tally.done == 3 and summary.tally.crashed == 0
    return {r["run_key"]: r for r in read_records(out / RECORDS_FILE).records}


def _assert_identical(a: dict, b: dict):
    assert set(a) == set(b) and len(a) == 3
    for key in a:
        assert stable_view(a[key]) == stable_view(b[key])


@pytest.fixture(scope="module")
def inline_records(tmp_path_factory):
    return _sweep("angled-01,garage-01,bay-reverse-01", tmp_path_factory.mktemp("inline"), InlineExecutor())


def test_local_pool_matches_inline(small_suite, tmp_path, inline_records):
    local = _sweep(small_suite, tmp_path, LocalExecutor(2))
    _assert_identical(inline_records, local)
    assert {r["host"]["executor"] for r in local.values()} == {"local"}
    assert len({r["host"]["pid"] for r in local.values()}) == 3  # a fresh worker per run
    assert all(r["cost"]["memory_method"] in ("vmhwm", "ru_maxrss") for r in local.values())


def test_ray_matches_local(small_suite, tmp_path, inline_records):
    if os.environ.get("PARKMIND_REQUIRE_RAY"):  # CI: the ray extra must be installed, never skip
        import ray  # noqa: F401
    pytest.importorskip("ray")
    ray_records = _sweep(small_suite, tmp_path, RayExecutor(num_cpus=2))
    _assert_identical(inline_records, ray_records)
    assert {r["host"]["executor"] for r in ray_records.values()} == {"ray"}


def test_ray_missing_is_a_config_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(ConfigError, match=r"pip install 'parkmind\[ray\]'"):
        make_executor("ray")
    assert "parkmind[ray]" in RAY_MISSING


def test_make_executor():
    assert isinstance(make_executor("local", workers=0), InlineExecutor)
    ex = make_executor("local", workers=3, fresh_workers=False)
    assert isinstance(ex, LocalExecutor) and ex.workers == 3 and not ex.fresh_workers
    assert LocalExecutor().workers >= 1
    with pytest.raises(ConfigError, match="unknown executor"):
        make_executor("slurm")
    with pytest.raises(ConfigError, match="workers"):
        LocalExecutor(-1)


def test_closing_the_iterator_stops_the_pool(small_suite, monkeypatch):
    from parkmind.bench.suite import resolve_suite
    from parkmind.bench.tasks import RunTask

    stopped = []
    original = LocalExecutor._stop

    def spy(pool):
        procs = list(pool._processes.values())
        original(pool)
        stopped.append([p.is_alive() for p in procs])

    monkeypatch.setattr(LocalExecutor, "_stop", staticmethod(spy))
    tasks = [RunTask(e.id, e.spec, e.hash, "hybrid-astar") for e in resolve_suite(small_suite)] * 4
    it = LocalExecutor(2).run(tasks)
    assert next(it)["outcome"] == "validated"
    it.close()  # what Ctrl-C in run_bench does: no more records, the workers are terminated
    assert len(stopped) == 1 and stopped[0] and not any(stopped[0])


def test_forkserver_preload_covers_the_run_code_and_not_matplotlib():
    """Workers fork from a server that imported every module a run uses (so a sweep runs the
    code it started with), and none of them pulls in matplotlib (figures are drawn by the main
    process)."""
    import subprocess
    import sys

    from parkmind.bench.executors import PRELOAD

    code = ("import importlib, sys\n"
            f"for m in {PRELOAD!r}: importlib.import_module(m)\n"
            "need = ['parkmind.decision.geometric.decider', 'parkmind.ocp.segment', 'parkmind.ocp.sequential',\n"
            "        'parkmind.validation.validator', 'parkmind.search.hybrid_astar', 'parkmind.decision.llm']\n"
            "missing = [m for m in need if m not in sys.modules]\n"
            "assert not missing, missing\n"
            "assert 'matplotlib' not in sys.modules\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
