"""Maneuver plans (eq. 2): plain types, the plan-file / LLM-reply schema, and the grounded form
(Algorithm 1, computed by :mod:`parkmind.ocp.grounding`)."""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.plan.schema": (
        "GOAL_HEADING_TOL",
        "GOAL_POSITION_TOL",
        "MAX_SEGMENTS",
        "MAX_SEGMENTS_EXTENDED",
        "PlanModel",
        "PlanSegmentModel",
        "anchor_problems",
        "load_plan",
        "parse_plan",
        "plan_json_schema",
        "plan_to_dict",
    ),
    "parkmind.plan.types": ("MODES", "GroundedSegment", "ManeuverPlan", "Mode", "PlanSegment"),
})

__all__ = [
    "GOAL_HEADING_TOL",
    "GOAL_POSITION_TOL",
    "MAX_SEGMENTS",
    "MAX_SEGMENTS_EXTENDED",
    "MODES",
    "GroundedSegment",
    "ManeuverPlan",
    "Mode",
    "PlanModel",
    "PlanSegment",
    "PlanSegmentModel",
    "anchor_problems",
    "load_plan",
    "parse_plan",
    "plan_json_schema",
    "plan_to_dict",
]
