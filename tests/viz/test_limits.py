"""Picture limits: every picture path of parkmind.viz refuses oversized pictures with a domain error."""

from __future__ import annotations

import numpy as np
import pytest

from parkmind.errors import ConfigError, PictureSizeError
from parkmind.scene.builtin import builtin_scene
from parkmind.trajectory import Trajectory
from parkmind.viz import animate_simulation, render_scene, render_simulation, render_trajectory, scene_png_bytes
from parkmind.viz.comparison_plot import Panel, render_comparison
from parkmind.viz.limits import (
    MAX_FIGURE_PIXELS,
    MAX_GIF_FRAMES,
    MAX_SIZE_PX,
    MIN_SIZE_PX,
    check_figure_px,
    check_frames,
    check_size_px,
)


@pytest.fixture(scope="module")
def scene():
    return builtin_scene("bay-reverse-01")


def line(scene, n: int = 30) -> Trajectory:
    x = np.linspace(scene.start.x, scene.start.x + 1.0, n)
    z = np.zeros(n)
    return Trajectory(t=0.1 * np.arange(n), x=x, y=np.full(n, scene.start.y), theta=np.full(n, scene.start.theta),
                      v=z, delta=z, a=z, steer_rate=z)


@pytest.mark.parametrize("size", [0, MIN_SIZE_PX - 1, MAX_SIZE_PX + 1, 10**8, 512.0, True, "768"])
def test_size_px_out_of_range_is_a_domain_error(size):
    with pytest.raises(PictureSizeError, match=f"{MIN_SIZE_PX} to {MAX_SIZE_PX}"):
        check_size_px(size)


def test_size_px_limits_are_accepted():
    assert check_size_px(MIN_SIZE_PX) == MIN_SIZE_PX and check_size_px(MAX_SIZE_PX) == MAX_SIZE_PX


@pytest.mark.parametrize("width, height", [(MAX_SIZE_PX + 1, 10), (10, 1e8), (float("nan"), 10), (0, 10),
                                           (MAX_SIZE_PX, MAX_FIGURE_PIXELS // MAX_SIZE_PX + 1)])
def test_figure_pixels_beyond_the_limit(width, height):
    with pytest.raises(PictureSizeError, match="smaller picture"):
        check_figure_px(width, height)


def test_frames_beyond_the_limit():
    assert check_frames(150, 640, 480) == 150
    with pytest.raises(PictureSizeError, match="max_frames"):
        check_frames(MAX_GIF_FRAMES + 1, 10, 10)
    with pytest.raises(PictureSizeError, match="fewer frames"):
        check_frames(MAX_GIF_FRAMES, MAX_SIZE_PX, 4000)


@pytest.mark.parametrize("draw", [
    lambda scene: render_scene(scene, size_px=10**8),
    lambda scene: scene_png_bytes(scene, size_px=MAX_SIZE_PX + 1),
    lambda scene: render_trajectory(scene, line(scene), size_px=10**5),
    lambda scene: render_scene(scene, size_px=64),
], ids=["scene", "scene-bytes", "trajectory", "too-small"])
def test_every_entry_point_refuses_a_huge_size_before_drawing(scene, draw):
    with pytest.raises(PictureSizeError):
        draw(scene)


def test_simulation_picture_and_gif_refuse_huge_sizes(scene, tmp_path):
    from parkmind.control import simulate

    reference = line(scene)
    sim = simulate(scene, reference)
    with pytest.raises(PictureSizeError):
        render_simulation(scene, reference, sim, size_px=10**6)
    with pytest.raises(PictureSizeError):
        animate_simulation(scene, reference, sim, tmp_path / "a.gif", size_px=10**6)
    assert not (tmp_path / "a.gif").exists()


def test_gif_frame_count_is_bounded(scene, tmp_path):
    from parkmind.control import simulate

    reference = line(scene, n=MAX_GIF_FRAMES + 50)
    sim = simulate(scene, reference)
    assert len(sim.trajectory) > MAX_GIF_FRAMES
    with pytest.raises(PictureSizeError, match="max_frames"):
        animate_simulation(scene, reference, sim, tmp_path / "a.gif", max_frames=len(sim.trajectory))


def test_comparison_with_too_many_panels_is_refused(scene):
    panels = [Panel(label=f"p{i}", trajectory=None) for i in range(60)]  # 60 x 200 px wide
    with pytest.raises(PictureSizeError):
        render_comparison(scene, panels)


@pytest.mark.parametrize("size", [16, MIN_SIZE_PX - 1, MAX_SIZE_PX + 1, 10**8])
def test_llm_scene_image_size_is_checked_with_the_settings(size):
    from parkmind.decision.llm.core import LLMSettings

    with pytest.raises(ConfigError, match="image_size_px"):
        LLMSettings(model="m", image_size_px=size)
    assert LLMSettings(model="m", image_size_px=MIN_SIZE_PX).image_size_px == MIN_SIZE_PX
