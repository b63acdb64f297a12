"""Where the runs execute: in this process, in a local process pool, or on a Ray cluster.

Every executor has ``run(tasks) -> Iterator[record]``, yielding each run's record as soon as it
is complete (in completion order, not task order). Records come from
:func:`parkmind.bench.tasks.execute` in every case, so for a deterministic planner they are
identical across executors apart from :data:`parkmind.bench.records.VOLATILE_FIELDS`.

* :class:`InlineExecutor`: runs in the calling process, one after the other (debugging,
  ``--workers 0``).
* :class:`LocalExecutor`: a :class:`concurrent.futures.ProcessPoolExecutor` with ``workers``
  processes (default ``os.cpu_count()``) from a ``forkserver`` that has the planners, deciders
  and OCP modules imported already (:data:`PRELOAD`), so a new worker costs a fork, not an
  interpreter start, and every run of a sweep runs the code the sweep started with. With ``fresh_workers``
  (default) every run gets a fresh process (``max_tasks_per_child=1``): each run pays its own
  NLP builds (the OCP layer caches built NLPs per process), its memory peak and time do not
  depend on which runs happened to precede it in the same worker, and a worker cannot grow to
  gigabytes of cached NLPs over a long sweep. (Values of ``max_tasks_per_child`` above 1 are not
  offered: on Python 3.11-3.13 they can deadlock the pool, CPython gh-115634.) A worker that
  dies (killed, out of memory, a crash in native code) turns the run it was executing into a
  crashed record; the other runs are resubmitted to a new pool.
* :class:`RayExecutor`: the same tasks as Ray tasks (``num_cpus=1`` each) on the cluster at
  ``address``, or on a local Ray started with ``num_cpus`` CPUs (all cores by default) and no
  dashboard. ``fresh_workers`` maps to ``max_calls=1``. Ray is an optional dependency
  (``pip install parkmind[ray]``), imported only here and only when this executor is used.

Worker processes ignore SIGINT: Ctrl-C reaches the main process only, which stops the workers,
so a run interrupted in flight leaves no record (and is run again by ``--resume``). Numerical
libraries in the workers run single-threaded (``OMP_NUM_THREADS=1`` etc., as Ray does), since the
parallelism is across runs.
"""

from __future__ import annotations

import os
import signal
from abc import ABC, abstractmethod
from typing import Iterable, Iterator, Sequence

from parkmind.bench.tasks import RunTask, execute, new_record
from parkmind.errors import ConfigError

EXECUTORS = ("local", "ray")
THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
# imported once in the forkserver: every planner, decider, OCP and validation module a run may use,
# so a run pays a fork rather than imports, and a sweep runs the code as it was when it started
# (a module imported lazily in a worker would be read from the source tree as it is by then)
# (parkmind.planning.registry: the package exports are lazy, the registry imports every planner)
PRELOAD = ["parkmind.bench.tasks", "parkmind.planning", "parkmind.planning.registry", "parkmind.control", "parkmind.io",
           "parkmind.decision.online", "parkmind.decision.geometric", "parkmind.decision.llm",
           "parkmind.knowledge", "parkmind.validation"]
MAX_BREAKS = 3  # a run caught in this many pool breakages is recorded as crashed even if not seen starting
RAY_MISSING = "--executor ray needs Ray, an optional dependency: pip install 'parkmind[ray]'"


def crashed_record(task: RunTask, message: str, *, executor: str, error_type: str = "WorkerError") -> dict:
    """A record for a run whose worker failed outside :func:`execute` (died, could not be
    scheduled): outcome ``crashed``, stage ``worker``."""
    rec = new_record(task)
    rec["error"] = {"stage": "worker", "type": error_type, "message": message, "traceback": None}
    rec["host"] = {"hostname": None, "pid": None, "executor": executor, "python": None}
    return rec


class Executor(ABC):
    """Runs tasks and yields their records as they complete."""

    name: str = ""

    @abstractmethod
    def run(self, tasks: Sequence[RunTask]) -> Iterator[dict]:
        """Yield one record per task, in completion order. Closing the iterator (or Ctrl-C)
        stops the runs still in flight without recording them."""

    def describe(self) -> dict:
        return {"name": self.name}


class InlineExecutor(Executor):
    """Run every task in this process, one after the other."""

    name = "inline"

    def run(self, tasks: Sequence[RunTask]) -> Iterator[dict]:
        for task in tasks:
            yield execute(task, executor=self.name)


# -- local process pool ----------------------------------------------------------------------------
_STARTED = None  # in a worker: queue of (pid, run_key) messages to the main process


def _init_worker(started) -> None:
    global _STARTED
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _STARTED = started


def _run_in_worker(task: RunTask) -> dict:
    if _STARTED is not None:
        _STARTED.put((os.getpid(), task.run_key))
    return execute(task, executor="local")


def _single_threaded_env() -> None:
    for name in THREAD_ENV:
        os.environ.setdefault(name, "1")


class LocalExecutor(Executor):
    """A local process pool of ``workers`` processes (default ``os.cpu_count()``); see the
    module docstring for ``fresh_workers``."""

    name = "local"

    def __init__(self, workers: int | None = None, *, fresh_workers: bool = True):
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise ConfigError(f"workers must be an integer >= 1 (or None for one per core), got {workers!r}")
        self.workers = workers or os.cpu_count() or 1
        self.fresh_workers = bool(fresh_workers)

    def describe(self) -> dict:
        return {"name": self.name, "workers": self.workers, "fresh_workers": self.fresh_workers}

    def _pool(self, started):
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        _single_threaded_env()
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(PRELOAD)
        return ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_init_worker, initargs=(started,),
                                   max_tasks_per_child=1 if self.fresh_workers else None)

    @staticmethod
    def _stop(pool) -> None:
        """Terminate the workers (our own processes: no record of a run cut off in flight), then
        shut the pool down. Killing first makes the pool's manager thread take its "broken pool"
        path, which cleans up and exits; shutting down first races with it on Python 3.11."""
        processes = list((getattr(pool, "_processes", None) or {}).values())
        for p in processes:
            if p.is_alive():
                p.terminate()
        for p in processes:
            p.join(timeout=5)
        pool.shutdown(wait=True, cancel_futures=True)

    def run(self, tasks: Sequence[RunTask]) -> Iterator[dict]:
        import multiprocessing
        import queue
        from concurrent.futures import as_completed
        from concurrent.futures.process import BrokenProcessPool

        pending = list(tasks)
        breaks: dict[str, int] = {}  # pool breakages each task was caught in
        while pending:
            started = multiprocessing.get_context("forkserver").Queue()
            pool = self._pool(started)
            futures = {pool.submit(_run_in_worker, t): t for t in pending}
            pending, broken, finished = [], [], set()
            try:
                for fut in as_completed(futures):
                    task = futures[fut]
                    try:
                        record = fut.result()
                    except BrokenProcessPool:
                        broken.append(task)
                        continue
                    except Exception as exc:  # noqa: BLE001 - e.g. a task that cannot be pickled
                        record = crashed_record(task, f"{type(exc).__name__}: {exc}", executor=self.name,
                                                error_type=type(exc).__name__)
                    finished.add(task.run_key)
                    yield record
            except BaseException:
                self._stop(pool)
                raise
            pool.shutdown(wait=True)
            if broken:
                running = set()
                while True:
                    try:
                        running.add(started.get(timeout=0.1)[1])
                    except queue.Empty:
                        break
                running -= finished
                for task in broken:
                    breaks[task.run_key] = breaks.get(task.run_key, 0) + 1
                    if task.run_key in running or breaks[task.run_key] >= MAX_BREAKS:  # its worker died under it
                        yield crashed_record(task, "the worker process died while running this run (killed, out of "
                                             "memory, or a crash in native code)", executor=self.name)
                    else:
                        pending.append(task)
            started.close()


# -- Ray ---------------------------------------------------------------------------------------
def _ray_execute(task: RunTask) -> dict:
    return execute(task, executor="ray")


def import_ray():
    """The ``ray`` module, or a ConfigError saying how to install it."""
    try:
        import ray
    except ImportError:
        raise ConfigError(RAY_MISSING) from None
    return ray


class RayExecutor(Executor):
    """Ray tasks on the cluster at ``address`` (None: a local Ray with ``num_cpus`` CPUs, started
    and shut down here, unless Ray is already initialised in this process)."""

    name = "ray"

    def __init__(self, address: str | None = None, num_cpus: int | None = None, *, fresh_workers: bool = True):
        self.ray = import_ray()
        if num_cpus is not None and (isinstance(num_cpus, bool) or not isinstance(num_cpus, int) or num_cpus < 1):
            raise ConfigError(f"num_cpus must be an integer >= 1, got {num_cpus!r}")
        self.address = address
        self.num_cpus = num_cpus
        self.fresh_workers = bool(fresh_workers)

    def describe(self) -> dict:
        return {"name": self.name, "address": self.address, "num_cpus": self.num_cpus,
                "fresh_workers": self.fresh_workers}

    def _init(self) -> bool:
        ray = self.ray
        if ray.is_initialized():
            return False
        if self.address:
            ray.init(address=self.address, log_to_driver=False)
        else:
            ray.init(num_cpus=self.num_cpus, include_dashboard=False, log_to_driver=False)
        return True

    def run(self, tasks: Sequence[RunTask]) -> Iterator[dict]:
        ray = self.ray
        if not tasks:
            return
        started_here = self._init()
        try:
            remote = ray.remote(num_cpus=1, max_retries=1, max_calls=1 if self.fresh_workers else 0)(_ray_execute)
            refs = {remote.remote(t): t for t in tasks}
            try:
                while refs:
                    done, _ = ray.wait(list(refs), num_returns=1)
                    for ref in done:
                        task = refs.pop(ref)
                        try:
                            record = ray.get(ref)
                        except Exception as exc:  # noqa: BLE001 - worker crash, task error inside Ray
                            record = crashed_record(task, f"{type(exc).__name__}: {exc}", executor=self.name,
                                                    error_type=type(exc).__name__)
                        yield record
            except BaseException:
                for ref in refs:
                    ray.cancel(ref, force=True)
                raise
        finally:
            if started_here:
                ray.shutdown()


def make_executor(name: str = "local", *, workers: int | None = None, address: str | None = None,
                  fresh_workers: bool = True) -> Executor:
    """``local`` (``workers=0``: :class:`InlineExecutor`) or ``ray`` (``workers`` = CPUs of a
    local Ray)."""
    if name == "local":
        if workers == 0:
            return InlineExecutor()
        return LocalExecutor(workers, fresh_workers=fresh_workers)
    if name == "ray":
        return RayExecutor(address, workers or None, fresh_workers=fresh_workers)
    raise ConfigError(f"unknown executor {name!r}; choose one of {', '.join(EXECUTORS)}")


def run_all(executor: Executor, tasks: Iterable[RunTask]) -> list[dict]:
    """Every record of ``tasks`` (convenience for scripts and tests)."""
    return list(executor.run(list(tasks)))
