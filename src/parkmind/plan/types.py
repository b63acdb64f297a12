"""Plain data types of the maneuver plan Pi = {(p_i, m_i, e_i)} (eq. 2) and of its grounding Gamma.

The pydantic schema for plan files (``plan/schema.py``) parses into these types.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from parkmind.scene.pose import Pose

Mode = Literal["forward", "reverse"]
MODES: tuple[str, ...] = ("forward", "reverse")


@dataclass(frozen=True, slots=True)
class PlanSegment:
    """One decision: drive in ``mode`` until the terminal-pose anchor, for ``rationale``."""

    anchor: Pose  # local frame
    mode: Mode
    rationale: str = ""

    @property
    def direction(self) -> int:
        """+1 forward, -1 reverse."""
        return 1 if self.mode == "forward" else -1


@dataclass(frozen=True, slots=True)
class ManeuverPlan:
    """An ordered list of segments; the last anchor is the goal."""

    segments: tuple[PlanSegment, ...]

    def __len__(self) -> int:
        return len(self.segments)


@dataclass(frozen=True, slots=True)
class GroundedSegment:
    """Gamma_i of Algorithm 1: the segment plus its terminal region T_i and terminal penalty.

    For the final segment ``is_final`` is true, ``anchor`` is the goal, ``radius`` and
    ``heading_tol`` are 0 (T_N = {p_g}) and ``rho`` is None.
    """

    index: int
    anchor: Pose
    mode: Mode
    rationale: str
    rho: float | None  # [m] clearance radius, eq. (3)
    radius: float  # [m] positional tolerance r_i, eq. (4)
    heading_tol: float  # [rad] Delta theta_tol, eq. (5)
    w_pos: float  # position weight, eq. (6)
    w_theta: float  # heading weight
    is_final: bool

    @property
    def direction(self) -> int:
        return 1 if self.mode == "forward" else -1
