"""Closed-loop pictures: the GIF animation and the static reference-vs-executed picture."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.image import imread
from PIL import Image
from shapely.geometry import Point

from parkmind.control import simulate
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import SEDAN
from parkmind.trajectory import Trajectory
from parkmind.viz import animate_simulation, render_simulation
from parkmind.viz.animation import frame_indices
from parkmind.viz.simulation_plot import COLLISION_COLOR, collision_point


def straight(x0: float, x1: float, n: int = 41, dt: float = 0.5) -> Trajectory:
    """Drive along y = 0 from x0 to x1 (forward if x1 > x0, else reverse), at rest at both ends."""
    x = np.linspace(x0, x1, n)
    v = np.full(n, np.sign(x1 - x0) * abs(x1 - x0) / ((n - 1) * dt))
    v[[0, -1]] = 0.0
    z = np.zeros(n)
    return Trajectory(t=dt * np.arange(n), x=x, y=z, theta=z, v=v, delta=z, a=z, steer_rate=z)


def forward_then_reverse() -> Trajectory:
    return Trajectory.concatenate([straight(0.0, 4.0), straight(4.0, 1.0)])


def scene_for(reference: Trajectory, obstacles=()) -> Scene:
    return Scene.build(
        name="corridor", workspace=[[-4.0, -4.0], [14.0, -4.0], [14.0, 4.0], [-4.0, 4.0]], obstacles=list(obstacles),
        start=[float(reference.x[0]), 0.0, 0.0], goal=[float(reference.x[-1]), 0.0, 0.0], vehicle=SEDAN,
    )


WALL = [[5.5, -1.5], [5.8, -1.5], [5.8, 1.5], [5.5, 1.5]]  # across the path of a 0 -> 10 m drive


@pytest.fixture(scope="module")
def nominal():
    ref = forward_then_reverse()
    scene = scene_for(ref)
    return scene, ref, simulate(scene, ref)


@pytest.fixture(scope="module")
def crash():
    ref = straight(0.0, 10.0)
    scene = scene_for(ref, [WALL])
    return scene, ref, simulate(scene, ref)


def _frames(path) -> list[np.ndarray]:
    im = Image.open(path)
    out = []
    for k in range(im.n_frames):
        im.seek(k)
        out.append(np.asarray(im.convert("RGB"), dtype=float) / 255.0)
    return out


def _count_color(rgb: np.ndarray, color: str, tol: float = 0.03) -> int:
    return int(np.count_nonzero(np.all(np.abs(rgb - np.asarray(to_rgb(color))) < tol, axis=-1)))


def test_frame_indices_are_even_unique_and_keep_both_ends():
    idx = frame_indices(1801, 150)
    assert len(idx) == 150 and idx[0] == 0 and idx[-1] == 1800
    assert np.all(np.diff(idx) > 0) and np.ptp(np.diff(idx)) <= 1
    np.testing.assert_array_equal(frame_indices(5, 150), np.arange(5))
    with pytest.raises(ValueError):
        frame_indices(10, 1)


def test_gif_has_the_requested_frames_and_the_car_moves(nominal, tmp_path):
    scene, ref, sim = nominal
    assert sim.status == "reached"
    out = animate_simulation(scene, ref, sim, tmp_path / "run.gif", max_frames=8, fps=5)
    im = Image.open(out)
    assert im.format == "GIF" and im.n_frames == 8 and max(im.size) == 640
    im.seek(0)
    first_ms = im.info["duration"]
    im.seek(7)
    assert first_ms == 200 and im.info["duration"] >= 1000  # 5 fps; the last frame is held
    frames = _frames(out)
    assert np.abs(frames[0] - frames[-1]).max() > 0.5  # the car and its path moved
    assert _count_color(frames[-1], COLLISION_COLOR) == 0


def test_gif_stays_small_for_a_long_run(nominal, tmp_path):
    scene, ref, sim = nominal
    out = animate_simulation(scene, ref, sim, tmp_path / "long.gif", max_frames=60)
    assert Image.open(out).n_frames == min(60, len(sim.t))
    assert out.stat().st_size < 1_500_000


def test_collision_appears_at_its_time(crash, tmp_path):
    scene, ref, sim = crash
    assert sim.status == "collision" and sim.collision.obstacle == 0
    frames = _frames(animate_simulation(scene, ref, sim, tmp_path / "crash.gif", max_frames=6))
    legend_only = _count_color(frames[0], COLLISION_COLOR)  # the legend's X
    assert _count_color(frames[-1], COLLISION_COLOR) > legend_only + 200  # red car outline and X


def test_collision_point_lies_in_the_overlap(crash):
    scene, _, sim = crash
    x, y = collision_point(scene, sim.collision)
    assert scene.obstacles[0].buffer(1e-6).contains(Point(x, y))


def test_static_picture_marks_the_collision(crash, nominal, tmp_path):
    scene, ref, sim = crash
    fig = render_simulation(scene, ref, sim, tmp_path / "crash.png")
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "collision" in labels and "reference" in labels
    assert "collision" in fig.axes[0].get_title()
    assert _count_color(imread(tmp_path / "crash.png")[..., :3], COLLISION_COLOR) > 300
    scene, ref, sim = nominal
    fig = render_simulation(scene, ref, sim, tmp_path / "ok.png")
    assert "collision" not in [t.get_text() for t in fig.legends[0].get_texts()]
    assert _count_color(imread(tmp_path / "ok.png")[..., :3], COLLISION_COLOR) == 0


def test_bad_arguments(nominal, tmp_path):
    scene, ref, sim = nominal
    with pytest.raises(ValueError, match=".gif"):
        animate_simulation(scene, ref, sim, tmp_path / "run.mp4")
    with pytest.raises(ValueError, match="fps"):
        animate_simulation(scene, ref, sim, tmp_path / "run.gif", fps=0)
