"""Exact geometry: footprints, membership in C_free, signed clearance, clearance radius, SDF."""

from parkmind.geometry.footprint import footprint  # eager: the function shadows its module's name
from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.geometry.footprint": ("body_corners", "footprint_corners", "footprints"),
    "parkmind.geometry.clearance": ("Clearance", "clearance_matrix", "clearances", "signed_clearance"),
    "parkmind.geometry.cspace": ("clearance_radius", "in_cfree", "in_cfree_many", "translational_cobstacle"),
    "parkmind.geometry.sdf": ("SignedDistanceField",),
    "parkmind.geometry.convex": ("convex_decomposition", "workspace_exterior_pieces"),
})

__all__ = ["body_corners", "footprint", "footprint_corners", "footprints"]
__all__ += ["Clearance", "clearance_matrix", "clearances", "signed_clearance"]
__all__ += ["clearance_radius", "in_cfree", "in_cfree_many", "translational_cobstacle"]
__all__ += ["SignedDistanceField"]
__all__ += ["convex_decomposition", "workspace_exterior_pieces"]
