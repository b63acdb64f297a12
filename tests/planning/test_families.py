"""Each Table I baseline on one built-in scene of every family (issue 5, "done when").

Per (baseline, family) one scene, chosen fast among those where the baseline validated in
``benchmarks/baselines.py`` (docs/planners.md): ``OK`` cases must return a trajectory that the
common validator accepts; ``FAIL`` cases are families the baseline is not built for (Direct OCP's
holonomic reference hides the turning manoeuvres of parallel, dead-end, aisle-exit and
l-corridor scenes; SMC-OCP's fixed anchors on Hybrid A*'s full-lock arcs leave short, tightly
curved single-gear segments in parallel scenes) and must fail cleanly: no
exception, a documented failure status with a message, within the budget.

The budget is generous (these runs take 0.1-15 s), so it never binds and the outcomes do not
depend on the machine's load; IPOPT stops on iteration limits.
"""

import json
import math

import pytest

from parkmind.io.results import dumps_result
from parkmind.planning import STATUSES, make_planner
from parkmind.scene.builtin import builtin_names, builtin_scene, family_of
from parkmind.validation import validate

BUDGET = 60.0  # [s]
OVERRUN = 2.0  # [s] a clean failure may end this much after the budget (docs/planners.md)
OK, FAIL = True, False
FAMILIES = ("bay-reverse", "parallel", "angled", "garage", "dead-end", "aisle-exit", "l-corridor", "clutter")

CASES = {
    "hybrid-astar": {
        "bay-reverse": ("bay-reverse-01", OK), "parallel": ("parallel-02", OK), "angled": ("angled-01", OK),
        "garage": ("garage-01", OK), "dead-end": ("dead-end-01", OK), "aisle-exit": ("aisle-exit-03", OK),
        "l-corridor": ("l-corridor-01", OK), "clutter": ("clutter-01", OK),
    },
    "ha-ocp": {
        "bay-reverse": ("bay-reverse-02", OK), "parallel": ("parallel-02", OK), "angled": ("angled-05", OK),
        "garage": ("garage-01", OK), "dead-end": ("dead-end-01", OK), "aisle-exit": ("aisle-exit-05", OK),
        "l-corridor": ("l-corridor-01", OK), "clutter": ("clutter-01", OK),
    },
    "direct-ocp": {
        "bay-reverse": ("bay-reverse-05", OK), "parallel": ("parallel-04", FAIL), "angled": ("angled-01", OK),
        "garage": ("garage-02", OK), "dead-end": ("dead-end-01", FAIL), "aisle-exit": ("aisle-exit-05", FAIL),
        "l-corridor": ("l-corridor-04", FAIL), "clutter": ("clutter-02", OK),
    },
    "smc-ocp": {
        "bay-reverse": ("bay-reverse-01", OK), "parallel": ("parallel-02", FAIL), "angled": ("angled-01", OK),
        "garage": ("garage-01", OK), "dead-end": ("dead-end-05", OK), "aisle-exit": ("aisle-exit-04", OK),
        "l-corridor": ("l-corridor-04", OK), "clutter": ("clutter-04", OK),
    },
}
PARAMS = [pytest.param(p, f, *CASES[p][f], id=f"{p}-{f}") for p in CASES for f in FAMILIES]
_PLANNERS = {}


def _planner(name):
    if name not in _PLANNERS:
        _PLANNERS[name] = make_planner(name)
    return _PLANNERS[name]


def test_every_baseline_has_one_scene_per_family():
    names = set(builtin_names())
    for planner, cases in CASES.items():
        assert tuple(cases) == FAMILIES, planner
        for family, (scene, _) in cases.items():
            assert scene in names and family_of(scene) == family
    assert {family_of(n) for n in names} == set(FAMILIES)


@pytest.mark.parametrize("planner, family, scene_name, expected", PARAMS)
def test_baseline_on_family(planner, family, scene_name, expected):
    scene = builtin_scene(scene_name)
    res = _planner(planner).plan(scene, budget=BUDGET)
    assert res.planner == planner and res.status in STATUSES and res.message
    assert res.timing["total"] <= BUDGET + OVERRUN
    json.loads(dumps_result(res.to_dict(scene)))  # strict JSON, success or not
    if expected:
        assert res.success and res.status == "validated", res.message
        assert validate(scene, res.trajectory, res.grounded).ok  # the common validator, re-run here
        tr = res.trajectory
        assert math.hypot(tr.x[-1] - scene.goal.x, tr.y[-1] - scene.goal.y) <= 0.05
        assert res.metrics is not None and res.metrics.path_length > 0.0
    else:
        assert not res.success and res.status not in ("validated", "error"), res.message
        assert res.validation is None or not res.validation.ok
