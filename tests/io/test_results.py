"""Reading result JSON back: the trajectory of planners with and without a sparse plan."""

from __future__ import annotations

import pytest

from parkmind.errors import SceneFormatError
from parkmind.io import reference_from_result, result_trajectory
from parkmind.planning.registry import make_planner
from parkmind.scene.builtin import builtin_scene

SCENE = builtin_scene("garage-01")


@pytest.fixture(scope="module")
def baseline() -> dict:
    data = make_planner("hybrid-astar").plan(SCENE, budget=30).to_dict(SCENE)
    assert data["plan"] is None and data["trajectory"] is not None
    return data


def test_a_result_without_a_plan_still_has_its_trajectory(baseline):
    traj = result_trajectory(baseline, SCENE)
    assert len(traj) == len(baseline["trajectory"]["t"]) > 2
    reference, validated = reference_from_result(baseline, SCENE)
    assert validated is baseline["success"] and len(reference) == len(traj)


def test_reference_errors_name_the_field(baseline):
    with pytest.raises(SceneFormatError, match="field 'plan': missing"):
        reference_from_result({k: v for k, v in baseline.items() if k != "plan"}, SCENE, source="r.json")
    with pytest.raises(SceneFormatError, match="field 'success'"):
        reference_from_result(dict(baseline, success="yes"), SCENE)
    assert reference_from_result(dict(baseline, trajectory=None), SCENE) == (None, baseline["success"])
    with pytest.raises(SceneFormatError, match="missing arrays"):
        result_trajectory(dict(baseline, trajectory={"t": [0.0]}), SCENE)
