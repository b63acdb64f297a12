"""IPOPT under the planning deadline (:mod:`parkmind.deadline`).

:class:`BudgetedIpopt` is IPOPT with an iteration callback that stops the solver once the active
deadline has passed ("User_Requested_Stop", reported as ``max_iter``), and (``isolate``) a
:class:`DeadlineGuard` that runs each call under a finite deadline in a forked child and kills
it :data:`~parkmind.deadline.DEADLINE_GRACE` after the deadline, since one IPOPT iteration can
last many seconds. The deadline is process state, not part of the NLP, so it never forces a
rebuild of a cached NLP. See ``docs/planners.md``.
"""

from __future__ import annotations

import math
import mmap
import os
import pickle
import select
import signal
import time
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from parkmind.deadline import DEADLINE_GRACE, current_deadline
from parkmind.ocp.solvers import Ipopt

KILLED_STATUS = "Killed_At_Deadline"  # return_status of a killed solve (outcome "max_iter")
DIED_STATUS = "Solver_Process_Died"  # return_status when the child ended without a result (outcome "failed")
_PROGRESS: list = []  # in an isolated child: the shared iteration counter
_READ_CHUNK = 1 << 20  # [bytes]


class _DeadlineCallback(ca.Callback):
    """IPOPT iteration callback: returns 1 (stop) once the active deadline has passed.

    All inputs are empty (CasADi skips the size checks of empty callback inputs), so one
    instance serves every NLP structure."""

    def __init__(self):
        ca.Callback.__init__(self)
        self.construct("parkmind_deadline", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "stop"

    def get_sparsity_in(self, i):
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        if _PROGRESS:  # inside an isolated solve: count the iterations for the parent
            _PROGRESS[0][0] += 1
        return [1 if current_deadline().expired() else 0]


_CALLBACK: list = []


def _deadline_callback() -> _DeadlineCallback:
    if not _CALLBACK:
        _CALLBACK.append(_DeadlineCallback())  # kept alive for the process: NLPs reference it
    return _CALLBACK[0]


@dataclass(frozen=True)
class BudgetedIpopt(Ipopt):
    """:class:`~parkmind.ocp.solvers.Ipopt` that also honours the active deadline.

    The iteration callback stops IPOPT at the first iteration after the deadline. With
    ``isolate`` (default) every call under a finite deadline also runs in a forked child process
    (:class:`DeadlineGuard`) that is killed :data:`DEADLINE_GRACE` after the deadline, because
    a single IPOPT iteration is not interruptible and can last many seconds (docs/planners.md).
    ``max_wall_time`` still bounds one call; the deadline bounds the whole planner."""

    isolate: bool = True

    def options(self) -> dict:
        opts = super().options()
        opts["iteration_callback"] = _deadline_callback()
        return opts

    def key(self) -> str:
        plain = Ipopt.key(self).removeprefix("ipopt:")
        return ("ipopt+deadline+isolated:" if self.isolate else "ipopt+deadline:") + plain

    def wrap(self, fn):
        """The built ``nlpsol`` function as called by the OCPs (see :func:`parkmind.ocp.transcription.build_nlp`)."""
        return DeadlineGuard(fn) if self.isolate else fn

    def outcome(self, stats) -> str:
        if str(stats.get("return_status", "")) in ("User_Requested_Stop", KILLED_STATUS):
            return "max_iter"  # stopped by the deadline: a limit, like Maximum_WallTime_Exceeded
        return super().outcome(stats)


def budgeted(options):
    """``options`` (any frozen dataclass with a ``solver``, e.g. ``PlanOptions``) with its IPOPT
    solver made deadline-aware (other back ends are kept)."""
    s = options.solver
    if isinstance(s, Ipopt) and not isinstance(s, BudgetedIpopt):
        s = BudgetedIpopt(**{f: getattr(s, f) for f in s.__dataclass_fields__})
    return replace(options, solver=s)


def _plain(value):
    """``value`` if it pickles (solver statistics), else its ``repr``."""
    try:
        pickle.dumps(value)
        return value
    except Exception:  # noqa: BLE001 - any unpicklable statistic is reported as text
        return repr(value)


class DeadlineGuard:
    """A built ``nlpsol`` function whose calls end by ``deadline + DEADLINE_GRACE`` at the latest.

    ``guard(**kwargs)`` and ``guard.stats()`` behave like the wrapped CasADi function. Under a
    finite deadline on a platform with ``os.fork`` the call runs in a forked child
    (which inherits the built NLP copy-on-write, so nothing is pickled or rebuilt; the result and
    the statistics come back through a pipe; ~3 ms overhead). A child still running
    :data:`DEADLINE_GRACE` after the deadline is killed; the call then returns the initial point
    ``x0`` with ``f = nan`` and the statistics ``return_status = KILLED_STATUS`` and
    ``iter_count`` = the iterations it had started. A solve that raised in the child raises
    ``RuntimeError`` with the same message here. Without a deadline, or without ``os.fork``, the
    call runs in this process (the iteration callback still stops it after the deadline). Results
    are ``casadi.DM`` as from CasADi.

    Because nothing of a solve stays in this process, the results do not depend on earlier solves
    of the same NLP (MUMPS work space grown by one call is not inherited by the next)."""

    def __init__(self, fn):
        self.fn = fn
        self._stats: dict = {}

    def stats(self) -> dict:
        return dict(self._stats)

    def __call__(self, **kwargs):
        if not current_deadline().finite or not hasattr(os, "fork"):
            out = self.fn(**kwargs)
            self._stats = self.fn.stats()
            return out
        return self._isolated(kwargs)

    def _isolated(self, kwargs):
        t0 = time.perf_counter()
        read_fd, write_fd = os.pipe()
        progress = np.frombuffer(mmap.mmap(-1, 8), dtype=np.int64)  # MAP_SHARED: seen by both processes
        pid = os.fork()
        if pid == 0:  # child: solve, send, exit without running any of the parent's exit handlers
            try:
                _die_with_parent()
                os.close(read_fd)
                _PROGRESS[:] = [progress]
                try:
                    out = self.fn(**kwargs)
                    payload = ("ok", {k: np.asarray(v) for k, v in out.items()},
                               {k: _plain(v) for k, v in self.fn.stats().items()})
                except BaseException as exc:  # noqa: BLE001 - reported to the parent
                    payload = ("error", f"{type(exc).__name__}: {exc}", None)
                with os.fdopen(write_fd, "wb") as fh:
                    fh.write(pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL))
            finally:
                os._exit(0)
        os.close(write_fd)
        data = None
        try:
            data = _read_until(read_fd, current_deadline().at + DEADLINE_GRACE)
        finally:
            os.close(read_fd)
            if data is None:
                os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        elapsed = time.perf_counter() - t0
        if not data:
            status = KILLED_STATUS if data is None else DIED_STATUS
            self._stats = {"return_status": status, "iter_count": max(int(progress[0]) - 1, 0), "success": False,
                           "t_wall_total": elapsed}
            return {"x": ca.DM(np.asarray(kwargs.get("x0", np.nan), dtype=float).ravel()), "f": ca.DM(np.nan)}
        kind, out, stats = pickle.loads(data)
        if kind == "error":
            self._stats = {"return_status": "Exception", "success": False}
            raise RuntimeError(out)
        self._stats = stats
        return {k: ca.DM(v) for k, v in out.items()}  # the types CasADi returns


def _die_with_parent() -> None:
    """Linux: SIGKILL this (child) process when its parent dies (``prctl(PR_SET_PDEATHSIG)``)."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass  # elsewhere a child outliving its parent still stops at the deadline (iteration callback)


def _read_until(fd: int, limit: float) -> bytes | None:
    """Everything the child writes to ``fd``; ``None`` if it has sent nothing by ``limit``
    (a ``time.perf_counter()`` value). Once data flows the rest is read without a limit."""
    if not math.isfinite(limit):
        limit = math.inf
    chunks: list[bytes] = []
    while True:
        timeout = None if chunks or not math.isfinite(limit) else limit - time.perf_counter()
        if timeout is not None and timeout <= 0.0:
            return None
        ready, _, _ = select.select([fd], [], [], timeout)
        if not ready:
            return None
        chunk = os.read(fd, _READ_CHUNK)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)
