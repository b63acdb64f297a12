"""Fixed plan files (tests/ocp/plans/<scene>.json), one per built-in family, solve and validate.

The files are plain maneuver plans (anchor, mode, rationale). Six were first proposed by the
geometric decider; dead-end-05 and l-corridor-04 take their anchors at the gear changes (and
mid-points) of a Hybrid A* route. All are kept as fixed inputs: this test exercises only the low-level layer
(grounding, sequential OCPs, validation) and does not run any decider.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from parkmind.io import load_scene
from parkmind.ocp.sequential import solve_plan
from parkmind.plan.schema import load_plan

PLANS = sorted((Path(__file__).parent / "plans").glob("*.json"))


@pytest.mark.parametrize("path", PLANS, ids=[p.stem for p in PLANS])
def test_fixed_plan_solves_and_validates(path):
    scene = load_scene(path.stem)
    plan = load_plan(path, scene)
    res = solve_plan(scene, plan)
    assert res.success, res.message
    assert res.metrics.terminal_position_error < 0.05
    mode_changes = sum(1 for a, b in zip(plan.segments, plan.segments[1:]) if a.mode != b.mode)
    assert res.metrics.gear_shifts == mode_changes  # each segment drives in its own mode


def test_the_fixtures_cover_every_family():
    from parkmind.scene.builtin import FAMILIES

    assert {load_scene(p.stem).family for p in PLANS} == set(FAMILIES)
