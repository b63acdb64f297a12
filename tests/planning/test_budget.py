"""The planning budget is honoured within a small tolerance, even when one IPOPT iteration is slow.

A budgeted solve under a deadline runs in a forked child (``DeadlineGuard``) that is killed
``DEADLINE_GRACE`` after the deadline; without a deadline it runs in this process. Results are
identical either way."""

import os
import time

import numpy as np
import pytest

from parkmind.deadline import DEADLINE_GRACE, solver_deadline
from parkmind.io import load_scene
from parkmind.ocp.budgeted import DIED_STATUS, KILLED_STATUS, BudgetedIpopt, DeadlineGuard
from parkmind.ocp.sequential import initial_state
from parkmind.ocp.signed import solve_signed
from parkmind.planning import make_planner
from parkmind.planning.refine import SIGNED_MAX_ITER, SIGNED_MAX_WALL
from parkmind.search import HybridAStarOptions, plan_hybrid_astar

SLACK = 1.0  # [s] allowed beyond deadline + grace for process start-up, post-processing, a loaded machine

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="the hard deadline needs os.fork")


class Fake:
    """Stands in for a CasADi nlpsol function."""

    def __init__(self, seconds=0.0, fail=False, die=False):
        self.seconds, self.fail, self.die = seconds, fail, die

    def __call__(self, **kwargs):
        time.sleep(self.seconds)
        if self.fail:
            raise RuntimeError("Error in Function::call for 'solver' [IpoptInterface]")
        if self.die:
            os._exit(3)
        return {"x": np.arange(3.0) + os.getpid() * 0.0, "f": 2.0, "pid": float(os.getpid())}

    def stats(self):
        return {"return_status": "Solve_Succeeded", "iter_count": 7, "iterations": {"obj": [1.0, 2.0]}}


def test_a_solve_overrunning_the_deadline_is_killed_and_returns_its_start():
    guard = DeadlineGuard(Fake(seconds=30.0))
    t0 = time.perf_counter()
    with solver_deadline(t0 + 0.3):
        out = guard(x0=np.array([1.0, 2.0, 3.0]))
    elapsed = time.perf_counter() - t0
    assert 0.3 + DEADLINE_GRACE - 0.05 <= elapsed < 0.3 + DEADLINE_GRACE + SLACK
    assert np.asarray(out["x"]).ravel().tolist() == [1.0, 2.0, 3.0] and np.isnan(float(out["f"]))
    stats = guard.stats()
    assert stats["return_status"] == KILLED_STATUS and stats["success"] is False
    assert BudgetedIpopt().outcome(stats) == "max_iter"


def test_a_solve_within_the_deadline_runs_in_a_child_and_returns_its_result():
    guard = DeadlineGuard(Fake())
    with solver_deadline(time.perf_counter() + 10.0):
        out = guard(x0=np.zeros(3))
    assert np.asarray(out["x"]).ravel().tolist() == [0.0, 1.0, 2.0] and float(out["f"]) == 2.0
    assert float(out["pid"]) != os.getpid()  # solved in the forked child
    assert guard.stats() == Fake().stats()


def test_without_a_deadline_the_solve_runs_in_this_process():
    guard = DeadlineGuard(Fake())
    out = guard(x0=np.zeros(3))
    assert out["pid"] == os.getpid() and guard.stats()["iter_count"] == 7


def test_errors_are_raised_and_a_dead_child_is_a_failed_solve():
    with solver_deadline(time.perf_counter() + 10.0):
        with pytest.raises(RuntimeError, match="IpoptInterface"):
            DeadlineGuard(Fake(fail=True))(x0=np.zeros(3))
        guard = DeadlineGuard(Fake(die=True))
        out = guard(x0=np.ones(3))
    assert guard.stats()["return_status"] == DIED_STATUS and BudgetedIpopt().outcome(guard.stats()) == "failed"
    assert np.asarray(out["x"]).ravel().tolist() == [1.0, 1.0, 1.0]


def test_isolated_and_in_process_solves_are_identical():
    scene = load_scene("angled-01")
    ha = plan_hybrid_astar(scene, HybridAStarOptions(time_budget=5.0))
    runs = []
    for deadline in (None, time.perf_counter() + 60.0):
        with solver_deadline(deadline):
            res = solve_signed(scene, initial_state(scene), None, ha.trajectory,
                               solver=BudgetedIpopt(max_iter=SIGNED_MAX_ITER, max_wall_time=SIGNED_MAX_WALL))
        runs.append(res)
    a, b = runs
    assert a.success and b.success and a.iterations == b.iterations
    assert np.array_equal(a.knots.x, b.knots.x) and np.array_equal(a.knots.v, b.knots.v)


def test_a_hopeless_whole_task_ocp_stops_within_its_budget():
    # clutter-01: Direct OCP's holonomic guess leads IPOPT into an iterate whose KKT systems make
    # single iterations last 10-15 s after ~25 s (MUMPS work space grown to 4000 %): the 60 s
    # budget used to end after 72-77 s (the slow iteration itself is reproduced by the Fake test
    # above). Here: the whole pipeline (grid search, NLP build, solve, checks) ends on time.
    scene = load_scene("clutter-01")
    budget = 5.0
    res = make_planner("direct-ocp").plan(scene, budget=budget)
    assert res.status == "budget_exhausted" and "budget" in res.message
    assert res.timing["total"] < budget + DEADLINE_GRACE + SLACK


def test_a_hard_scene_on_a_tight_budget_ends_in_time_with_its_result():
    """The geometric decider's scene model, its searches and the OCPs all stop at the deadline."""
    from parkmind.planning.request import PlanRequest, plan_scene

    budget = 2.0
    t0 = time.perf_counter()
    outcome = plan_scene(load_scene("dead-end-03"), PlanRequest(budget=budget, knowledge="empty"))
    elapsed = time.perf_counter() - t0
    assert elapsed < budget + SLACK, elapsed
    assert outcome.data["status"] == "budget_exhausted" and "time budget exhausted" in outcome.data["message"]
    assert outcome.data["attempts"]  # the attempt made is recorded
