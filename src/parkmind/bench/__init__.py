"""Benchmark harness: the paper's evaluation protocol (§IV), Tables I and II, reports, scale-out on Ray.

>>> from parkmind.bench import BenchConfig, run_bench, LocalExecutor
>>> summary = run_bench(BenchConfig(suite="builtin", planners=("hybrid-astar",), simulate=True),
...                     "/tmp/bench", executor=LocalExecutor(2))          # doctest: +SKIP
>>> build_outputs("/tmp/bench")      # tables, figures and report.html from the records only  # doctest: +SKIP

Modules: :mod:`~parkmind.bench.suite` (suites -> scenes), :mod:`~parkmind.bench.tasks` (a run,
its key, :func:`execute`), :mod:`~parkmind.bench.measure` (time and memory of a run),
:mod:`~parkmind.bench.records` (JSONL records, resume), :mod:`~parkmind.bench.executors`
(inline, local process pool, Ray), :mod:`~parkmind.bench.tables` (Tables I and II),
:mod:`~parkmind.bench.report` (report.html), :mod:`~parkmind.bench.sweep` (:func:`run_bench`).
See docs/bench.md.
"""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.bench.executors": (
        "EXECUTORS",
        "Executor",
        "InlineExecutor",
        "LocalExecutor",
        "RayExecutor",
        "make_executor",
    ),
    "parkmind.bench.records": ("RECORDS_FILE", "RecordFile", "RecordWriter", "read_records", "stable_view"),
    "parkmind.bench.report": ("Outputs", "build_outputs"),
    "parkmind.bench.suite": ("SceneEntry", "resolve_suite", "scene_hash"),
    "parkmind.bench.sweep": ("BenchConfig", "BenchSummary", "Tally", "build_tasks", "run_bench"),
    "parkmind.bench.tables": ("MethodStats", "table1", "table2", "write_table2", "write_tables"),
    "parkmind.bench.tasks": ("ABLATIONS", "DeciderSpec", "RunTask", "execute"),
})

__all__ = [
    "ABLATIONS",
    "EXECUTORS",
    "RECORDS_FILE",
    "BenchConfig",
    "BenchSummary",
    "DeciderSpec",
    "Executor",
    "InlineExecutor",
    "LocalExecutor",
    "MethodStats",
    "Outputs",
    "RayExecutor",
    "RecordFile",
    "RecordWriter",
    "RunTask",
    "SceneEntry",
    "Tally",
    "build_outputs",
    "build_tasks",
    "execute",
    "make_executor",
    "read_records",
    "resolve_suite",
    "run_bench",
    "scene_hash",
    "stable_view",
    "table1",
    "table2",
    "write_table2",
    "write_tables",
]
