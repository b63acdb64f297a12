"""Low-level layer: one optimal-control problem per grounded segment (paper eq. 7-8).

``solve_segment(scene, x_init, seg, options, transcription=MultipleShooting(...), solver=Ipopt(...))``
returns a :class:`SegmentResult` of plain numpy (no CasADi types leave this package). Modules:
``model`` (kinematic bicycle, integrators), ``collision`` (convex pieces, separating-hyperplane
rows), ``guess`` (Dubins initial guesses), ``transcription`` (multiple shooting, cached NLPs),
``solvers`` (solver objects), ``evaluate`` (independent checks, diagnostics), ``segment``
(orchestration, retries), ``result`` (result dataclasses). See docs/ocp.md.
"""

from parkmind.ocp.result import STATUSES, SegmentDiagnostics, SegmentResult, TryRecord, Violation
from parkmind.ocp.segment import D_SAFE, CostWeights, SegmentOptions, solve_segment
from parkmind.ocp.solvers import CasadiSolver, Ipopt
from parkmind.ocp.transcription import MultipleShooting

__all__ = [
    "D_SAFE",
    "STATUSES",
    "CasadiSolver",
    "CostWeights",
    "Ipopt",
    "MultipleShooting",
    "SegmentDiagnostics",
    "SegmentOptions",
    "SegmentResult",
    "TryRecord",
    "Violation",
    "solve_segment",
]
