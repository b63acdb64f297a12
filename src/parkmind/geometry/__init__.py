"""Exact geometry: footprints, membership in C_free, signed clearance, clearance radius, SDF."""

from parkmind.geometry.footprint import body_corners, footprint, footprint_corners, footprints
from parkmind.geometry.clearance import Clearance, clearance_matrix, clearances, signed_clearance
from parkmind.geometry.cspace import clearance_radius, in_cfree, in_cfree_many, translational_cobstacle
from parkmind.geometry.sdf import SignedDistanceField
from parkmind.geometry.convex import convex_decomposition, workspace_exterior_pieces

__all__ = ["body_corners", "footprint", "footprint_corners", "footprints"]
__all__ += ["Clearance", "clearance_matrix", "clearances", "signed_clearance"]
__all__ += ["clearance_radius", "in_cfree", "in_cfree_many", "translational_cobstacle"]
__all__ += ["SignedDistanceField"]
__all__ += ["convex_decomposition", "workspace_exterior_pieces"]
