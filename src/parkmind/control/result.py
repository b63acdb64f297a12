"""Result of one closed-loop run: outcome, executed states and controls, errors, first collision."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from parkmind.kinematics import get_model
from parkmind.trajectory import Trajectory

Status = Literal["reached", "collision", "boundary", "timeout", "goal_missed"]
STATUSES: tuple[str, ...] = ("reached", "collision", "boundary", "timeout", "goal_missed")

GOAL_POSITION_TOL = 0.50  # [m] paper §IV: closed-loop success within 0.50 m of the goal position
GOAL_HEADING_TOL_DEG = 10.0  # [deg] and 10 degrees of the goal heading
MAX_SIMULATED_TIME = 1800.0  # [s] simulated time of one closed-loop run at most (bounds simulate's work: 36 000 steps at dt = 0.05 s)


def _num(value: float) -> float | None:
    """JSON-safe float (inf/NaN become None)."""
    return float(value) if math.isfinite(value) else None


@dataclass(frozen=True, eq=False)
class Collision:
    """First footprint violation of a run (local frame).

    ``time`` [s] of the first executed state whose footprint is not in C_free, ``pose`` that
    state ``(x, y, theta)``; ``kind`` ``'obstacle'`` or ``'boundary'`` and ``obstacle`` the
    obstacle index (None for the boundary) of the deepest violation there; ``depth`` [m] its
    exact penetration depth (minimum translation out, :mod:`parkmind.geometry.clearance`; 0 for
    touching); ``contact_time`` [s] the first contact inside the preceding control period, found
    by bisection on the integrated motion (within ``CONTACT_TIME_TOL``).
    """

    time: float
    kind: Literal["obstacle", "boundary"]
    obstacle: int | None
    pose: tuple[float, float, float]
    depth: float
    contact_time: float

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        return {
            "time": self.time,
            "kind": self.kind,
            "obstacle": self.obstacle,
            "pose": [self.pose[0] + origin[0], self.pose[1] + origin[1], self.pose[2]],
            "depth": _num(self.depth),
            "contact_time": self.contact_time,
        }


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Outcome of :func:`parkmind.control.simulate` (paper §IV "Evaluation metrics").

    ``success`` = ``plan_validated and status == 'reached'``. ``status``: ``'reached'`` (stopped
    at the end of the last gear segment within ``GOAL_POSITION_TOL`` and ``GOAL_HEADING_TOL_DEG``
    of the scene's goal, no violation), ``'collision'`` / ``'boundary'`` (first violation an
    obstacle / the workspace boundary; counted once per run), ``'timeout'`` (time limit reached
    before the final stop), ``'goal_missed'`` (finished outside the tolerance).

    Arrays have one entry per executed knot ``k`` (time ``t[k] = k dt``); ``a`` and
    ``steer_rate`` are the executed (saturated, disturbed) controls held from knot k to k+1, the
    last entry repeating the previous one (the :class:`~parkmind.trajectory.Trajectory`
    convention); ``segment`` the index of the segment tracked at knot k (the gear segments, also
    cut where the reference stops in gear unless ``stop_at_reference_stops`` is off);
    ``lateral_error`` [m] the rear-axle cross-track error to the current segment (left of travel
    positive) and ``heading_error`` [rad] ``wrap(theta - theta_ref)`` there. Error statistics are
    over all knots.
    """

    success: bool
    status: Status
    plan_validated: bool
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    delta: np.ndarray
    a: np.ndarray
    steer_rate: np.ndarray
    segment: np.ndarray
    lateral_error: np.ndarray
    heading_error: np.ndarray
    final_position_error: float  # [m] to the scene goal
    final_heading_error_deg: float  # [deg]
    max_lateral_error: float  # [m]
    rms_lateral_error: float  # [m]
    max_heading_error_deg: float  # [deg]
    rms_heading_error_deg: float  # [deg]
    collision: Collision | None
    duration: float  # [s]
    time_limit: float  # [s]
    segments_total: int
    segments_completed: int
    message: str = ""
    # the vehicle model; for "diffdrive" ``delta`` holds omega [rad/s] and ``steer_rate`` the yaw
    # acceleration [rad/s^2]
    kinematics: str = "bicycle"

    @property
    def trajectory(self) -> Trajectory:
        """The executed run as a :class:`~parkmind.trajectory.Trajectory` (segment = gear segment)
        in the model's columns."""
        model = get_model(self.kinematics)
        states = np.column_stack([self.x, self.y, self.theta, self.v, self.delta])
        controls = np.column_stack([self.a, self.steer_rate])
        return Trajectory.from_arrays(self.t, states[:, : model.nx], controls, self.segment, self.kinematics)

    @property
    def collided(self) -> bool:
        """An obstacle collision or boundary violation happened (the paper's collision count)."""
        return self.collision is not None

    def summary(self) -> dict:
        """Scalars only (for tables and logs)."""
        return {
            "success": self.success,
            "status": self.status,
            "plan_validated": self.plan_validated,
            "final_position_error": _num(self.final_position_error),
            "final_heading_error_deg": _num(self.final_heading_error_deg),
            "max_lateral_error": self.max_lateral_error,
            "rms_lateral_error": self.rms_lateral_error,
            "max_heading_error_deg": self.max_heading_error_deg,
            "rms_heading_error_deg": self.rms_heading_error_deg,
            "duration": self.duration,
            "time_limit": self.time_limit,
            "segments_total": self.segments_total,
            "segments_completed": self.segments_completed,
            "message": self.message,
        }

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        """JSON-ready dict; positions shifted by ``origin`` (local -> world)."""
        d = self.summary()
        d["collision"] = None if self.collision is None else self.collision.to_dict(origin)
        d["trajectory"] = self.trajectory.to_dict(origin)
        d["lateral_error"] = self.lateral_error.tolist()
        d["heading_error"] = self.heading_error.tolist()
        return d
