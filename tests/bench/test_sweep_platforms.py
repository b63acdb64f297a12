"""Planners that do not support a platform are not run on its scenes; all refusing is exit 2."""

import pytest

from parkmind.bench import BenchConfig
from parkmind.bench.suite import resolve_suite
from parkmind.bench.sweep import build_tasks, run_bench, unsupported_runs
from parkmind.errors import UnsupportedPlatformError

SUITE = "robot-dock-01,bay-reverse-01"


def test_robot_scenes_run_only_planners_that_support_the_robot():
    entries = resolve_suite(SUITE)
    assert [e.kinematics for e in entries] == ["diffdrive", "bicycle"]
    config = BenchConfig(suite=SUITE, planners=("se-llm-ocp", "hybrid-astar", "ha-ocp", "direct-ocp"))
    tasks = build_tasks(config, entries, kb_version="kb-x", kb_path=None)
    pairs = {(t.scene_id, t.planner) for t in tasks}
    assert ("robot-dock-01", "se-llm-ocp") in pairs and ("bay-reverse-01", "ha-ocp") in pairs
    assert ("robot-dock-01", "hybrid-astar") in pairs  # in-place rotation primitives (search/in_place.py)
    assert not {("robot-dock-01", "ha-ocp"), ("robot-dock-01", "direct-ocp")} & pairs
    assert unsupported_runs(config, entries) == {"ha-ocp": ["robot-dock-01"], "direct-ocp": ["robot-dock-01"]}


def test_a_suite_no_planner_supports_is_refused(tmp_path):
    config = BenchConfig(suite="builtin:robot", planners=("ha-ocp", "smc-ocp"))
    with pytest.raises(UnsupportedPlatformError, match="no planner of ha-ocp, smc-ocp supports"):
        run_bench(config, tmp_path / "out")
