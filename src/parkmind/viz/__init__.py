"""Pictures of scenes and trajectories. The only subpackage that imports matplotlib.

Figures are plain :class:`matplotlib.figure.Figure` objects on the Agg canvas (no pyplot, no
display). Every function returns the Figure; pass ``path=`` to also write PNG/SVG/PDF.
"""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.viz.animation": ("animate_simulation",),
    "parkmind.viz.scene_plot": ("render_scene", "scene_png_bytes"),
    "parkmind.viz.simulation_plot": ("render_simulation",),
    "parkmind.viz.trajectory_plot": ("motion_direction", "render_trajectory", "trajectory_png_bytes"),
})

__all__ = [
    "animate_simulation",
    "motion_direction",
    "render_scene",
    "render_simulation",
    "render_trajectory",
    "scene_png_bytes",
    "trajectory_png_bytes",
]
