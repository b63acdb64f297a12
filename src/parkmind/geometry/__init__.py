"""Exact geometry: footprints, membership in C_free, signed clearance, clearance radius, SDF."""

from parkmind.geometry.footprint import body_corners, footprint, footprint_corners, footprints

__all__ = ["body_corners", "footprint", "footprint_corners", "footprints"]
