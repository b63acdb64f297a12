"""The geometric decider for vehicles that turn in place (decision.geometric.inplace)."""

import math

from parkmind.decision.base import DecisionContext
from parkmind.decision.geometric import GeometricDecider
from parkmind.decision.geometric.inplace import InPlacePlanner
from parkmind.scene import Scene, vehicle_preset
from parkmind.scene.builtin import builtin_scene


def test_partition_plan_reverses_out_then_drives_forward():
    scene = builtin_scene("robot-partition")
    plan, notes = InPlacePlanner(scene).plan()
    assert plan is not None, notes
    modes = [s.mode for s in plan.segments]
    assert modes[0] == "reverse" and set(modes[1:]) == {"forward"}
    assert plan.segments[-1].anchor == scene.goal
    first = plan.segments[0].anchor
    assert abs(first.theta - scene.start.theta) < 1e-9  # it backs straight out of the aisle
    assert first.y < scene.params["hall_width"]  # ... into the hall, where it can turn


def test_decider_proposes_for_the_robot_and_widens_the_margin_on_retry():
    scene = builtin_scene("robot-dock-01")
    decider = GeometricDecider()
    first = decider.propose(scene, DecisionContext(attempt=0, max_attempts=3))
    assert first.plan is not None and first.plan.segments[-1].anchor == scene.goal
    assert "margin 0.10 m" in first.notes[0]
    again = decider.propose(scene, DecisionContext(attempt=1, max_attempts=3))
    assert "margin 0.15 m" in again.notes[0]


def test_no_plan_when_nothing_connects():
    robot = vehicle_preset("diffdrive")
    # two rooms without a door
    scene = Scene.build(name="closed", workspace=[[0, 0], [3, 0], [3, 0.9], [6, 0.9], [6, 3], [0, 3]], obstacles=[],
                        start=[1.0, 2.0, 0.0], goal=[5.0, 2.0, math.pi], vehicle=robot)
    scene2 = Scene.build(name="wall", workspace=[[0, 0], [6, 0], [6, 3], [0, 3]],
                         obstacles=[[[2.9, 0], [3.1, 0], [3.1, 3], [2.9, 3]]], start=[1.0, 1.5, 0.0],
                         goal=[5.0, 1.5, math.pi], vehicle=robot, check=False)
    assert InPlacePlanner(scene).plan()[0] is not None  # the 0.9 m strip is not needed: the rooms connect above it
    proposal = GeometricDecider().propose(scene2, DecisionContext(attempt=0, max_attempts=3))
    assert proposal.plan is None and "no plan for the robot" in proposal.error
