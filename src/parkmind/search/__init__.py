"""Search-based planning: Hybrid A* with Reeds–Shepp analytic expansion (Dolgov et al. 2008).

>>> from parkmind.search import HybridAStarOptions, plan_hybrid_astar
>>> result = plan_hybrid_astar(scene, HybridAStarOptions(time_budget=2.0))   # doctest: +SKIP
>>> result.status, result.trajectory                                          # doctest: +SKIP

See docs/hybrid-astar.md for the design, the constants and what the paper leaves open.
"""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.search.assemble": ("gear_grounded_segments",),
    "parkmind.search.hybrid_astar": ("plan_hybrid_astar",),
    "parkmind.search.options": ("HybridAStarOptions", "HybridAStarResult"),
    "parkmind.search.pieces": ("Piece",),
    "parkmind.search.reeds_shepp": (
        "OmplReedsShepp",
        "RSPath",
        "RSSegment",
        "reeds_shepp_length",
        "reeds_shepp_path",
    ),
})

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
