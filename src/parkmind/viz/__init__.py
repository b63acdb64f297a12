"""Pictures of scenes and trajectories. The only subpackage that imports matplotlib.

Figures are plain :class:`matplotlib.figure.Figure` objects on the Agg canvas (no pyplot, no
display). Every function returns the Figure; pass ``path=`` to also write PNG/SVG/PDF.
"""

from parkmind.viz.animation import animate_simulation
from parkmind.viz.scene_plot import render_scene, scene_png_bytes
from parkmind.viz.simulation_plot import render_simulation
from parkmind.viz.trajectory_plot import motion_direction, render_trajectory, trajectory_png_bytes

__all__ = [
    "animate_simulation",
    "motion_direction",
    "render_scene",
    "render_simulation",
    "render_trajectory",
    "scene_png_bytes",
    "trajectory_png_bytes",
]
