"""What both tracking controllers report at the end of a closed-loop run.

:func:`violation` — the deepest violation of a pose known to be outside C_free;
:func:`final_outcome` — the run's status and message from its last pose, its first collision
and whether the controller finished (``SimulationResult`` statuses, docs/control.md).
"""

from __future__ import annotations

import math

import numpy as np

from parkmind.control.result import GOAL_HEADING_TOL_DEG, GOAL_POSITION_TOL, Collision
from parkmind.geometry import clearance_matrix
from parkmind.scene.pose import wrap_angle
from parkmind.scene.scene import Scene


def violation(scene: Scene, pose) -> tuple[str, int | None, float]:
    """Deepest violation of a pose known not to be in C_free: ``(kind, obstacle, depth [m])``."""
    row = clearance_matrix(scene, np.asarray(pose, dtype=float)[None, :])[0]
    m = len(scene.obstacles)
    candidates = [(row[j], "obstacle", j) for j in range(m) if row[j] <= 0.0]
    if row[m] < 0.0:
        candidates.append((row[m], "boundary", None))
    if not candidates:  # in_cfree and the clearances disagree only at exact touching
        j = int(np.argmin(row))
        return ("boundary", None, 0.0) if j == m else ("obstacle", j, 0.0)
    value, kind, j = min(candidates, key=lambda c: c[0])
    return kind, j, float(-value)


def final_outcome(scene: Scene, final_pose, collision: Collision | None, finished: bool,
                  time_limit: float) -> tuple[str, str, float, float]:
    """``(status, message, position error [m], heading error [deg])`` of a run that ended at
    ``final_pose`` (x, y, theta): its first collision if any, else reached / goal_missed when the
    controller ``finished``, else timeout."""
    goal = scene.goal
    pos_err = float(math.hypot(final_pose[0] - goal.x, final_pose[1] - goal.y))
    head_err = float(math.degrees(abs(wrap_angle(final_pose[2] - goal.theta))))
    if collision is not None:
        status = "collision" if collision.kind == "obstacle" else "boundary"
        what = f"collision with obstacle {collision.obstacle}" if collision.kind == "obstacle" else "boundary violation"
        message = f"first {what} at t = {collision.time:.2f} s (depth {collision.depth:.3f} m)"
    elif finished:
        ok = pos_err <= GOAL_POSITION_TOL and head_err <= GOAL_HEADING_TOL_DEG
        status = "reached" if ok else "goal_missed"
        message = f"stopped {pos_err:.3f} m / {head_err:.2f} deg from the goal"
    else:
        status = "timeout"
        message = f"not finished within the time limit {time_limit:.1f} s"
    return status, message, pos_err, head_err
