"""The planner interface: result JSON, budget checks, error capture, the registry."""

import math

import numpy as np
import pytest

from parkmind.decision.base import Decider, Feedback, Proposal
from parkmind.errors import ConfigError, SolverError
from parkmind.planning import PLANNERS, STATUSES, Budget, Planner, PlannerResult, make_planner
from parkmind.planning.direct_ocp import DirectOCPPlanner
from parkmind.planning.ha_ocp import HAOCPOptions, HAOCPPlanner
from parkmind.planning.hybrid_astar import HybridAStarPlanner
from parkmind.planning.se_llm_ocp import SELLMOCPPlanner
from parkmind.planning.smc_ocp import SMCOCPOptions, SMCOCPPlanner
from parkmind.scene.builtin import builtin_scene
from parkmind.search import HybridAStarOptions
from parkmind.trajectory import Trajectory
from parkmind.validation import Metrics

SCENE = builtin_scene("angled-01")
COMMON_KEYS = {"format", "scene", "success", "status", "message", "plan", "grounding", "trajectory", "validation",
               "metrics", "timing", "segments", "planner", "attempts", "diagnostics"}


class Raising(Planner):
    name = "raising"

    def _plan(self, scene, budget):
        raise SolverError("back end missing")


class Fixed(Planner):
    name = "fixed"

    def _plan(self, scene, budget):
        tr = Trajectory(t=[0.0, 1.0], x=[0.0, 1.0], y=[0.0, 0.0], theta=[0.0, 0.0], v=[1.0, 1.0], delta=[0.0, 0.0],
                        a=[0.0, 0.0], steer_rate=[0.0, 0.0])
        m = Metrics(0, 0.0, 0.0, math.nan, math.nan, 1.0, 1.0)
        return PlannerResult(self.name, False, "validation_failed", "made up", tr, (), None, m, {"x": 1.0},
                             diagnostics={"k": 1}, extra={"failed_segment": None})


def test_registry_names_and_classes():
    assert PLANNERS == ("se-llm-ocp", "hybrid-astar", "direct-ocp", "ha-ocp", "smc-ocp")
    classes = [SELLMOCPPlanner, HybridAStarPlanner, DirectOCPPlanner, HAOCPPlanner, SMCOCPPlanner]
    for name, cls in zip(PLANNERS, classes):
        p = make_planner(name)
        assert isinstance(p, cls) and p.name == name and p.describe()["name"] == name
    assert isinstance(make_planner(), SELLMOCPPlanner)


def test_registry_passes_options_and_rejects_unknown():
    opts = HAOCPOptions(search=HybridAStarOptions(n_steer=7))
    assert make_planner("ha-ocp", options=opts).options is opts
    assert make_planner("smc-ocp", options=SMCOCPOptions(fractions=(0.5, 1.0))).options.fractions == (0.5, 1.0)
    with pytest.raises(ConfigError, match="unknown planner 'rrt'.*se-llm-ocp"):
        make_planner("rrt")
    with pytest.raises(ConfigError, match="no argument"):
        make_planner("hybrid-astar", decider="geometric")
    with pytest.raises(ConfigError, match="decider"):
        make_planner("se-llm-ocp", decider="nope")
    with pytest.raises(ValueError, match="fractions"):
        SMCOCPOptions(fractions=(0.5, 0.9))


def test_se_llm_ocp_accepts_a_decider_object():
    class Never(Decider):
        name = "never"

        def propose(self, scene, context):
            return Proposal(plan=None, error="no idea")

        def feedback(self, scene, evidence, context):
            return Feedback(text="", evidence=evidence)

    res = make_planner("se-llm-ocp", decider=Never()).plan(SCENE, budget=10.0)
    assert not res.success and res.status == "attempts_exhausted" and res.message == "no idea"
    assert len(res.attempts) == 3 and res.decider["name"] == "never" and res.trajectory is None
    d = res.to_dict(SCENE)
    assert COMMON_KEYS <= set(d) and d["decider"]["name"] == "never" and d["plan"] is None


def test_budget_must_be_positive():
    for bad in (0.0, -1.0, math.inf, math.nan, True, "60"):
        with pytest.raises(ConfigError, match="budget"):
            Fixed().plan(SCENE, budget=bad)


def test_domain_errors_become_a_failed_result():
    res = Raising().plan(SCENE, budget=1.0)
    assert not res.success and res.status == "error" and "back end missing" in res.message
    assert res.timing["budget"] == 1.0 and res.timing["total"] >= 0.0


def test_to_dict_has_the_common_keys_and_nulls_non_finite_metrics():
    res = Fixed().plan(SCENE, budget=1.0)
    d = res.to_dict(SCENE)
    assert COMMON_KEYS <= set(d)
    assert "decider" not in d and d["failed_segment"] is None
    assert d["metrics"]["terminal_position_error"] is None and d["metrics"]["path_length"] == 1.0
    assert d["timing"]["x"] == 1.0 and "total" in d["timing"] and d["attempts"] == [] and d["diagnostics"] == {"k": 1}
    assert d["trajectory"]["x"] == [0.0, 1.0] and d["planner"] == "fixed"
    assert set(STATUSES) >= {"validated", "budget_exhausted", "no_path", "ocp_failed", "segment_failed"}


def test_budget_object():
    b = Budget(0.0, 2.0)
    assert b.seconds == 2.0 and b.exhausted and b.remaining == 0.0
    assert np.isfinite(b.elapsed)
