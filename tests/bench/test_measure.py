"""Per-run cost measurement: CPU time of forked children counts (the OCPs solve there)."""

import os
import time

import pytest

from parkmind.bench.measure import MemoryProbe


def _burn(seconds: float) -> None:
    t0 = time.process_time()
    x = 0
    while time.process_time() - t0 < seconds:
        x += 1


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_cpu_time_includes_forked_children():
    probe = MemoryProbe.start()
    pid = os.fork()
    if pid == 0:  # child: burn CPU, exit without cleanup
        _burn(0.3)
        os._exit(0)
    os.waitpid(pid, 0)
    cost = probe.stop()
    assert cost["cpu_time_children"] >= 0.25
    assert cost["cpu_time"] >= cost["cpu_time_children"]
    assert cost["peak_rss_children_mb"] > 0


def test_cpu_time_of_this_process_alone():
    probe = MemoryProbe.start()
    _burn(0.2)
    cost = probe.stop()
    assert cost["cpu_time_children"] < 0.05
    assert 0.18 <= cost["cpu_time"] < cost["wall_time"] + 0.05
