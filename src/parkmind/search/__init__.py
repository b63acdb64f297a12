"""Search-based planning: Hybrid A* with Reeds–Shepp analytic expansion (Dolgov et al. 2008).

>>> from parkmind.search import HybridAStarOptions, plan_hybrid_astar
>>> result = plan_hybrid_astar(scene, HybridAStarOptions(time_budget=2.0))   # doctest: +SKIP
>>> result.status, result.trajectory                                          # doctest: +SKIP

See docs/hybrid-astar.md for the design, the constants and what the paper leaves open.
"""

from parkmind.search.assemble import gear_grounded_segments
from parkmind.search.hybrid_astar import plan_hybrid_astar
from parkmind.search.options import HybridAStarOptions, HybridAStarResult
from parkmind.search.pieces import Piece
from parkmind.search.reeds_shepp import OmplReedsShepp, RSPath, RSSegment, reeds_shepp_length, reeds_shepp_path

__all__ = [
    "HybridAStarOptions",
    "HybridAStarResult",
    "OmplReedsShepp",
    "Piece",
    "RSPath",
    "RSSegment",
    "gear_grounded_segments",
    "plan_hybrid_astar",
    "reeds_shepp_length",
    "reeds_shepp_path",
]
