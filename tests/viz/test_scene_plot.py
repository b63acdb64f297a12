"""Scene pictures: one per family (PNG and SVG), labels, sizes, frames, the no-matplotlib rule."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.image import imread

from parkmind.io import scene_from_dict, scene_to_dict
from parkmind.scene.builtin import builtin_scene, builtin_suite
from parkmind.viz import render_scene, scene_png_bytes
from parkmind.viz._draw import figure_size_px, nice_steps


def first_of_each_family():
    seen = {}
    for scene in builtin_suite():
        seen.setdefault(scene.family, scene)
    return list(seen.values())


FIRSTS = first_of_each_family()


def texts(fig) -> list[str]:
    return [t.get_text() for ax in fig.axes for t in ax.texts]


@pytest.mark.parametrize("scene", FIRSTS, ids=[s.name for s in FIRSTS])
def test_png_per_family(scene, tmp_path):
    out = tmp_path / f"{scene.name}.png"
    fig = render_scene(scene, out)
    assert out.stat().st_size > 10_000
    img = imread(out)
    h, w = img.shape[:2]
    assert max(w, h) == 768 and min(w, h) >= 0.45 * 768
    assert (w, h) == figure_size_px(scene, 768)
    assert img[..., :3].std() > 0.05  # not a blank canvas
    labels = texts(fig)
    assert {"start", "goal"} <= set(labels)
    assert {str(i) for i in range(len(scene.obstacles))} <= set(labels)
    assert scene.name in fig.axes[0].get_title()


@pytest.mark.parametrize("scene", FIRSTS, ids=[s.name for s in FIRSTS])
def test_svg_per_family(scene, tmp_path):
    out = tmp_path / f"{scene.name}.svg"
    render_scene(scene, out)
    svg = out.read_text(encoding="utf-8")
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    assert ">start<" in svg and ">goal<" in svg  # text is kept as text (svg.fonttype none)
    for i in range(len(scene.obstacles)):
        assert f">{i}<" in svg


def test_png_bytes_and_size():
    scene = builtin_scene("bay-reverse-01")
    data = scene_png_bytes(scene, size_px=512)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert max(w, h) == 512


def test_shifted_scene_says_local_frame_in_title():
    d = scene_to_dict(builtin_scene("bay-reverse-01"))
    shift = np.array([512_345.0, 4_001_234.0])

    def move(xy):
        return (np.asarray(xy, dtype=float) + shift).tolist()

    d["workspace"] = move(d["workspace"])
    d["obstacles"] = [move(o) for o in d["obstacles"]]
    for key in ("start", "goal"):
        d[key] = move(d[key][:2]) + [d[key][2]]
    far = scene_from_dict(d)
    assert far.origin != (0.0, 0.0)
    title = render_scene(far).axes[0].get_title()
    assert "local frame" in title and f"{far.origin[0]:.10g}" in title
    assert "local frame" not in render_scene(builtin_scene("bay-reverse-01")).axes[0].get_title()


def test_draw_into_given_axes_and_custom_title():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4))
    ax1, ax2 = fig.subplots(1, 2)
    scene = builtin_scene("bay-reverse-01")
    assert render_scene(scene, ax=ax2, title="custom", show_grid=False) is fig
    assert ax2.get_title() == "custom" and not ax1.texts and "start" in [t.get_text() for t in ax2.texts]


def test_unsupported_suffix(tmp_path):
    with pytest.raises(ValueError, match="unsupported picture format"):
        render_scene(builtin_scene("bay-reverse-01"), tmp_path / "x.bmp")


def test_missing_directory_is_oserror(tmp_path):
    with pytest.raises(OSError):
        render_scene(builtin_scene("bay-reverse-01"), tmp_path / "nope" / "x.png")


@pytest.mark.parametrize(
    ("extent", "steps"), [(20.0, (5.0, 1.0)), (40.0, (5.0, 1.0)), (45.0, (5.0, 1.0)), (10.0, (2.0, 1.0)),
                          (18.0, (2.0, 1.0)), (19.0, (5.0, 1.0)), (6.0, (1.0, 0.2)), (70.0, (10.0, 2.0))]
)
def test_nice_steps(extent, steps):
    assert nice_steps(extent) == pytest.approx(steps)


def test_core_modules_do_not_import_matplotlib():
    code = (
        "import sys, parkmind, parkmind.io, parkmind.geometry, parkmind.scene.builtin, parkmind.cli.main;"
        "parkmind.scene.builtin.builtin_suite();"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib');"
        "print(bad[:3]); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
