"""Re-validate a result file's trajectory instead of trusting its ``"success"`` flag.

``parkmind validate`` and ``parkmind simulate`` read result files that anyone can edit; a file
whose trajectory was tampered with may still say ``"success": true``. :func:`recheck_result`
grounds the file's plan again (Algorithm 1) -- or, for planners without a sparse plan, one
segment per gear (:func:`parkmind.ocp.signed.gear_grounded`) -- and runs the independent
validator on the trajectory.
"""

from __future__ import annotations

from parkmind.ocp.grounding import GroundingParams, ground_plan
from parkmind.ocp.signed import gear_grounded
from parkmind.plan.types import ManeuverPlan
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.validation.validator import ValidationReport, validate


def recheck_result(scene: Scene, plan: ManeuverPlan | None, trajectory: Trajectory, *,
                   soft_constraints: bool = True) -> ValidationReport:
    """The validator's verdict on ``trajectory`` against ``plan`` grounded on ``scene`` (or one
    segment per gear when ``plan`` is None)."""
    if plan is None:
        grounded = gear_grounded(scene, trajectory)
    else:
        grounded = ground_plan(plan, scene, GroundingParams(soft_constraints=soft_constraints))
    return validate(scene, trajectory, tuple(grounded))
