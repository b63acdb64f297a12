"""Per-run cost: wall time, CPU time and peak memory of the process that runs one benchmark run.

* wall time: ``time.perf_counter()`` around the whole run (scene loading, planning, closed loop);
* CPU time: ``time.process_time()`` (user + system time of all threads of this process; IPOPT,
  MUMPS and BLAS threads included) plus the CPU time of the child processes that ended during the
  run (``getrusage(RUSAGE_CHILDREN)``: the segment OCPs solve in forked children under a deadline,
  see :class:`parkmind.ocp.budgeted.DeadlineGuard`); ``cpu_time_children`` is that share;
* peak memory: the peak resident set size *of this run*. On Linux the kernel's high-water mark
  ``VmHWM`` (``/proc/self/status``) is reset at the start of the run by writing ``5`` to
  ``/proc/self/clear_refs`` (Linux >= 4.0) and read at its end, so the peak is per run even in a
  worker process that has run other tasks before (a reused Ray worker, ``--workers 0``).
  Where that is not possible the process-lifetime peak ``getrusage(RUSAGE_SELF).ru_maxrss`` is
  used instead; :attr:`MemoryProbe.method` says which (``"vmhwm"`` or ``"ru_maxrss"``). The peak
  includes the interpreter and the imported modules (``rss_start_mb`` is the resident size at
  the start of the run, so ``peak_rss_mb - rss_start_mb`` is what the run added).
  ``peak_rss_children_mb`` is the largest resident size of any child process of the worker
  (``ru_maxrss`` of ``RUSAGE_CHILDREN``; a lifetime value, per run only in a fresh worker, which
  the local executor gives every run; shared copy-on-write pages count in both).
"""

from __future__ import annotations

import re
import resource
import sys
import time
from dataclasses import dataclass
from pathlib import Path

_STATUS = Path("/proc/self/status")
_CLEAR_REFS = Path("/proc/self/clear_refs")
_KB = 1024.0  # [bytes per kB]


def _status_kb(field: str) -> float | None:
    """A ``kB`` field of /proc/self/status (``VmRSS``, ``VmHWM``), None where unavailable."""
    try:
        m = re.search(rf"^{field}:\s+(\d+)\s+kB", _STATUS.read_text(), re.MULTILINE)
    except OSError:
        return None
    return float(m.group(1)) if m else None


def rss_mb() -> float | None:
    """Current resident set size of this process [MB] (Linux; None elsewhere)."""
    kb = _status_kb("VmRSS")
    return None if kb is None else kb / _KB


def _ru_maxrss_mb(who: int = resource.RUSAGE_SELF) -> float:
    peak = resource.getrusage(who).ru_maxrss
    return peak / (_KB * _KB) if sys.platform == "darwin" else peak / _KB  # bytes on macOS, kB on Linux


def children_cpu() -> float:
    """User + system CPU time [s] of this process's ended (waited-for) child processes."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def reset_peak() -> bool:
    """Reset this process's peak-RSS counter (VmHWM); True on success."""
    try:
        _CLEAR_REFS.write_text("5")
    except OSError:
        return False
    return _status_kb("VmHWM") is not None


@dataclass
class MemoryProbe:
    """Measure one run: ``probe = MemoryProbe.start()`` ... ``probe.stop()`` -> cost dict."""

    wall0: float
    cpu0: float
    rss_start_mb: float | None
    method: str
    child_cpu0: float = 0.0

    @classmethod
    def start(cls) -> "MemoryProbe":
        method = "vmhwm" if reset_peak() else "ru_maxrss"
        return cls(time.perf_counter(), time.process_time(), rss_mb(), method, children_cpu())

    def peak_mb(self) -> float:
        if self.method == "vmhwm":
            kb = _status_kb("VmHWM")
            if kb is not None:
                return kb / _KB
        return _ru_maxrss_mb()

    def stop(self) -> dict:
        """``wall_time``, ``cpu_time``, ``cpu_time_children`` [s], ``peak_rss_mb``, ``rss_start_mb``,
        ``peak_rss_children_mb`` [MB], ``memory_method``."""
        children = children_cpu() - self.child_cpu0
        return {
            "wall_time": time.perf_counter() - self.wall0,
            "cpu_time": time.process_time() - self.cpu0 + children,
            "cpu_time_children": children,
            "peak_rss_mb": self.peak_mb(),
            "peak_rss_children_mb": _ru_maxrss_mb(resource.RUSAGE_CHILDREN),
            "rss_start_mb": self.rss_start_mb,
            "memory_method": self.method,
        }
