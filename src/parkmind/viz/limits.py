"""Documented limits on picture sizes, checked in one place that every picture path passes.

Every figure of :mod:`parkmind.viz` is created by ``_draw.new_figure`` (scene, trajectory,
simulation, comparison, GIF frames), which calls :func:`check_figure_px`; the GIF writer also
calls :func:`check_frames`. So ``parkmind scenes show --size``, ``--png`` / ``--gif`` of
``plan`` / ``solve`` / ``simulate``, the web render endpoints and the LLM scene image are all
bounded: a picture of 1e8 px is refused with a :class:`~parkmind.errors.PictureSizeError`
before any pixel is allocated. No matplotlib here: the LLM settings import these numbers.
See docs/cli.md ("Picture sizes").
"""

from __future__ import annotations

import math

from parkmind.errors import PictureSizeError

MIN_SIZE_PX = 128  # [px] shortest accepted longer side (smaller pictures are not legible)
MAX_SIZE_PX = 8192  # [px] longest accepted side of a picture
MAX_FIGURE_PIXELS = 40_000_000  # [px] width x height of one figure (about 160 MB of RGBA)
MAX_GIF_FRAMES = 1_000  # [-] frames of one animation
MAX_GIF_PIXELS = 400_000_000  # [px] frames x width x height of one animation (the frames are held in memory)


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def check_size_px(size_px, *, name: str = "size_px") -> int:
    """``size_px`` (the longer side of a picture) within ``MIN_SIZE_PX..MAX_SIZE_PX``."""
    if not _is_int(size_px) or not MIN_SIZE_PX <= size_px <= MAX_SIZE_PX:
        raise PictureSizeError(f"{name} must be an integer from {MIN_SIZE_PX} to {MAX_SIZE_PX} px, got {size_px!r}; "
                               "pick a size in that range")
    return size_px


def check_figure_px(width_px: float, height_px: float) -> None:
    """A figure of ``width_px`` x ``height_px`` pixels is within the limits."""
    for name, value in (("width", width_px), ("height", height_px)):
        if not (math.isfinite(value) and 1 <= value <= MAX_SIZE_PX):
            raise PictureSizeError(f"picture {name} {value!r} px is outside 1..{MAX_SIZE_PX} px; "
                                   "ask for a smaller picture (fewer panels or a smaller size)")
    if width_px * height_px > MAX_FIGURE_PIXELS:
        raise PictureSizeError(f"picture of {width_px:.0f} x {height_px:.0f} px exceeds {MAX_FIGURE_PIXELS:,} px; "
                               "ask for a smaller picture")


def check_frames(max_frames, width_px: int, height_px: int) -> int:
    """``max_frames`` frames of ``width_px`` x ``height_px`` within the GIF limits."""
    if not _is_int(max_frames) or not 2 <= max_frames <= MAX_GIF_FRAMES:
        raise PictureSizeError(f"max_frames must be an integer from 2 to {MAX_GIF_FRAMES}, got {max_frames!r}")
    if max_frames * width_px * height_px > MAX_GIF_PIXELS:
        raise PictureSizeError(f"{max_frames} frames of {width_px} x {height_px} px exceed {MAX_GIF_PIXELS:,} px; "
                               "use fewer frames or a smaller size")
    return max_frames
