"""Low-level layer: one optimal-control problem per grounded segment (paper eq. 7-8).

``solve_segment(scene, x_init, seg, options, transcription=MultipleShooting(...), solver=Ipopt(...))``
returns a :class:`SegmentResult` of plain numpy (no CasADi types leave this package). Modules:
``model`` (kinematic bicycle, integrators), ``collision`` (convex pieces, separating-hyperplane
rows), ``guess`` (Dubins initial guesses), ``transcription`` (multiple shooting, cached NLPs),
``solvers`` (solver objects), ``evaluate`` (independent checks, diagnostics), ``segment``
(orchestration, retries), ``result`` (result dataclasses). See docs/ocp.md.
"""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.ocp.result": ("STATUSES", "SegmentDiagnostics", "SegmentResult", "TryRecord", "Violation"),
    "parkmind.ocp.segment": ("D_SAFE", "CostWeights", "SegmentOptions", "solve_segment"),
    "parkmind.ocp.solvers": ("CasadiSolver", "Ipopt"),
    "parkmind.ocp.transcription": ("MultipleShooting",),
})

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
