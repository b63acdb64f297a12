"""The ``geometric`` decider: the embedded, deterministic maneuver planner (no network).

It proposes staging poses from the scene geometry (driving out of the goal and the start with the
vehicle model, open-area reorientation poses), searches mode sequences of single-gear segments
whose Dubins guesses (the segment OCP's own initial guesses) are collision-free with a margin,
ranks them by length, gear changes and clearance, and revises them from failure evidence.
See ``docs/decision-geometric.md``.

>>> from parkmind.decision.geometric import GeometricDecider
>>> decider = GeometricDecider(max_segments=4)      # options: GeometricOptions fields
"""

from parkmind.decision.geometric.decider import GeometricDecider, SceneModel
from parkmind.decision.geometric.knowledge import KnowledgeRules, read_rules
from parkmind.decision.geometric.options import GeometricOptions

__all__ = ["GeometricDecider", "GeometricOptions", "KnowledgeRules", "SceneModel", "read_rules"]
